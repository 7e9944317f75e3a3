#pragma once
// The paper models selectable at run time: one factory, one options struct holding each
// model's options, and the names the command lines use ("softmax", "physics", "isometric").

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/models/isometric_model.hpp"
#include "papertrack/models/paper_model.hpp"
#include "papertrack/models/physics_model.hpp"
#include "papertrack/models/softmax_model.hpp"

namespace papertrack::models {

/// Each model's options; make_model uses the member of the kind it makes.
struct ModelOptions {
  SoftMaxOptions softmax;
  PhysicsOptions physics;
  IsometricOptions isometric;
};

/// A new model of this kind for the layout. Throws std::invalid_argument for options out of range.
std::unique_ptr<PaperModel> make_model(ModelKind kind, const markers::SheetLayout& layout,
                                       const ModelOptions& options = {});

/// "softmax", "physics" or "isometric" (to_string(ModelKind)); nothing for any other name.
std::optional<ModelKind> model_kind_from_name(std::string_view name);
/// The kinds of a list of names (a program's --models), in order. Throws std::invalid_argument
/// "unknown model 'x' (softmax, physics or isometric)" for a name that is none.
std::vector<ModelKind> model_kinds_from_names(const std::vector<std::string>& names);

}  // namespace papertrack::models

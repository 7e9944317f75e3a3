#include "papertrack/models/make_model.hpp"

#include <stdexcept>

namespace papertrack::models {

std::unique_ptr<PaperModel> make_model(ModelKind kind, const markers::SheetLayout& layout,
                                       const ModelOptions& options) {
  switch (kind) {
    case ModelKind::kSoftMax:
      return std::make_unique<SoftMaxModel>(layout, options.softmax);
    case ModelKind::kPhysics:
      return std::make_unique<PhysicsModel>(layout, options.physics);
    case ModelKind::kIsometric:
      return std::make_unique<IsometricModel>(layout, options.isometric);
  }
  throw std::invalid_argument("unknown model kind");
}

std::optional<ModelKind> model_kind_from_name(std::string_view name) {
  for (const ModelKind kind : {ModelKind::kSoftMax, ModelKind::kPhysics, ModelKind::kIsometric}) {
    if (name == to_string(kind)) return kind;
  }
  return std::nullopt;
}

std::vector<ModelKind> model_kinds_from_names(const std::vector<std::string>& names) {
  std::vector<ModelKind> kinds;
  for (const std::string& name : names) {
    const auto kind = model_kind_from_name(name);
    if (!kind)
      throw std::invalid_argument("unknown model '" + name + "' (softmax, physics or isometric)");
    kinds.push_back(*kind);
  }
  return kinds;
}

}  // namespace papertrack::models

#pragma once
// A non-owning view of an 8-bit grey image: what every vision stage takes as input.

#include <cstddef>
#include <cstdint>

namespace papertrack::vision {

struct GreyImageView {
  const std::uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  std::ptrdiff_t stride = 0;  // bytes from one row to the next

  const std::uint8_t* row(int y) const { return data + y * stride; }
  bool empty() const { return data == nullptr || width <= 0 || height <= 0; }
};

}  // namespace papertrack::vision

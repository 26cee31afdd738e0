#include "telemanip/devices/dsa/pad_layout.hpp"

namespace telemanip::devices::dsa {

int matrix_offset(int matrix) {
  int offset = 0;
  for (int m = 0; m < matrix; ++m) {
    offset += (m % 2 == 0) ? kProximalCellsX * kProximalCellsY : kDistalCellsX * kDistalCellsY;
  }
  return offset;
}

std::array<int, kTexels> distal_pad_indices(int matrix, bool mirror_columns) {
  constexpr int kWideRows = 8;  // rows 0..7 of the layout (y = 12..5) are 6 wide
  std::array<int, kTexels> idx{};
  const int base = matrix_offset(matrix);
  int i = 0;
  for (int row = 0; row < kDistalCellsY; ++row) {
    const int y = kDistalCellsY - 1 - row;
    const int width = row < kWideRows ? kDistalCellsX : kDistalCellsX - 2;
    const int first_x = row < kWideRows ? 0 : 1;
    for (int c = 0; c < width; ++c) {
      const int x = mirror_columns ? kDistalCellsX - 1 - (first_x + c) : first_x + c;
      idx[i++] = base + y * kDistalCellsX + x;
    }
  }
  return idx;
}

}  // namespace telemanip::devices::dsa

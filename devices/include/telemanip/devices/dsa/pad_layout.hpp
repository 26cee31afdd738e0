#pragma once
// Where the Checker's 68-texel distal pad sits in the DSACON32m's 486-texel frame.
//
// A distal matrix is 6 x 13 cells, y = 0 at the fingertip; rows y = 0..4 have the outer two
// columns masked (011110), rows y = 5..12 are 6 wide: 8 x 6 + 5 x 4 = 68 active texels. The
// Checker's layout counts rows from the distal joint (row 0 = y 12) and its narrow rows' four
// columns are cells x = 1..4. mirror_columns flips x for a pad mounted the other way round.
#include <array>
#include <cstdint>
#include <span>

#include "telemanip/devices/dsa/dsa_protocol.hpp"
#include "telemanip/devices/hand.hpp"

namespace telemanip::devices::dsa {

// Offset of matrix m (0..5) in the frame: matrices alternate proximal (84) and distal (78).
int matrix_offset(int matrix);
// The frame index of each of the 68 layout texels on distal matrix m (1, 3 or 5).
std::array<int, kTexels> distal_pad_indices(int matrix, bool mirror_columns);

}  // namespace telemanip::devices::dsa

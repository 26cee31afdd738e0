#pragma once
// A line contact's load, given back to every pad column the line crosses.
//
// Why: the pad collider (pad_collider.hpp) hands the solver only the ends of a line contact
// (the columns where the depth along the line bends), not one contact per column: the
// constraint projection and the solver scale with the contact rows, and a line pressed flat
// is fully described by its ends. The solver's two end forces carry the line's whole load and
// moment; the pad's pressure image must still show the line, one patch per column it crosses.
#include <cstdint>
#include <span>

namespace telemanip::sim {

// Which of a pad's columns in touch the solver is given, as a bit mask over the columns.
// touching: the columns pressed into the object (bit k: column k), depth_m their depths.
// Each run of adjacent touching columns keeps its two end columns, and any column between
// whose depth departs from the straight line between the kept columns on either side by more
// than kLineDepthTolerance of the run's deepest (a curved object pressed across several
// columns, whose middle is deeper): the depth between kept columns is then linear, as the
// solver's two contacts at a segment's ends make it.
std::uint32_t line_contact_columns(std::span<const double> depth_m, std::uint32_t touching);

// A tenth of the deepest: far above the depth differences of a flat face across the ridged
// columns (rounding, < 1e-9 m), far below a curved object's drop across a column (3.4 mm
// apart, r = 100 mm: 58 um, about the whole depth of a held object).
inline constexpr double kLineDepthTolerance = 0.1;

// Where the solver's two contacts sit on a line of n >= 3 evenly spaced columns that reduced
// to its two ends, as a fraction of the way from the first column to the last: at t and 1 - t,
// each standing for n / 2 columns. Why there and not at the end columns: n contacts along a
// line resist the rigid motions of the pad against the object (pressing, tilting across the
// pad, twisting about its normal) through the sum, first and second moment of their positions;
// two at t and 1 - t with n / 2 each have the same three (Gauss's two-point rule), two at the
// ends have twice the second moment of six. The depth along a flat line is linear, so the
// contacts there are the line's own points.
double line_end_fraction(int n);

// One segment of a line: the solver's forces at its two ends [N] and the columns between them.
// Writes share_n[k] for k = 0..n-1 (n >= 2, k = 0 and n-1 the ends, evenly spaced): the force
// at each column, >= 0, summing to f_first_n + f_last_n and with the same first moment
// about the segment (so the centre of pressure is unchanged). The load is spread as evenly as
// that allows: a linear density where it stays >= 0, else the steepest such density (zero at
// the light end) plus the rest at the heavy end.
void spread_segment_load(double f_first_n, double f_last_n, std::span<double> share_n);

}  // namespace telemanip::sim

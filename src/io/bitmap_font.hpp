// A 5 x 8 bitmap font (ASCII subset) for labels on quick-look images; internal to sphflood_io.
#pragma once

#include <string_view>

namespace sphflood::io::detail {

// Each glyph is 5 columns by 8 rows: capitals and digits use rows 0-6, lowercase has its x-height
// in rows 2-6 and descenders (g j p q y , _) reach row 7. One blank column separates characters.
// No font library is among the allowed dependencies, and a quick-look needs only numbers, units
// and a title, so a hand-drawn bitmap scaled by an integer factor is enough and always crisp.
inline constexpr int kGlyphWidth = 5;
inline constexpr int kGlyphHeight = 8;
inline constexpr int kGlyphAdvance = kGlyphWidth + 1;

// Whether the font draws `c` (digits, A-Z, a-z, space and . , - + = / ^ ( ) % : _ [ ] * ? ! < >
// ' #). Other characters are drawn as '?'.
bool has_glyph(char c);

// Ink at (col, row) of the glyph for `c`, 0 <= col < kGlyphWidth, 0 <= row < kGlyphHeight.
bool glyph_pixel(char c, int col, int row);

// Size in pixels of `text` drawn at integer `scale` (no trailing gap).
int text_width(std::string_view text, int scale);
inline int text_height(int scale) { return kGlyphHeight * scale; }

}  // namespace sphflood::io::detail

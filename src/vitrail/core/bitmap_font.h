#pragma once
// A 5x7 pixel font for the few labels vitrail draws into its own images (the false-colour
// legend, the plots of analysis/plot.h, the hours under a contact sheet's frames): digits, the
// punctuation of numbers, dates and units, A-Z, and the lower-case letters of the units (c d e
// h l m u x; other lower-case letters are drawn as capitals). No Debian package in the
// project's list renders text; this is the smallest thing that does.
#include <string>

#include "vitrail/core/image.h"

namespace vitrail {

constexpr int kGlyphWidth = 5, kGlyphHeight = 7, kGlyphAdvance = 6;

// Width in pixels of `text` drawn at `scale` (each font pixel a scale x scale square).
int text_width(const std::string& text, int scale = 1);
// Draws `text` with its top-left corner at (x, y) in colour `rgb` (channels 0..2 of `image`);
// characters without a glyph are drawn as a box, pixels outside the image are skipped.
void draw_text(ImageF& image, int x, int y, const std::string& text, const float rgb[3], int scale = 1);
// The same with the text's vertical centre at yc.
void draw_text_centred(ImageF& image, int x, int yc, const std::string& text, const float rgb[3], int scale = 1);

}  // namespace vitrail

#pragma once
// The HUD drawn onto the read-back RGBA image (top-to-bottom rows) with a built-in 5x7 bitmap
// font: tick and sim time, speed, gear, PLAYING / PAUSED / REPLAYING, the damper clamp count
// once one has bound; and the optional legend of the debug shapes.
#include <cstdint>
#include <string>
#include <vector>

#include "sim_server/core/world.hpp"
#include "sim_server/render/frame_service.hpp"

namespace tunesim {

constexpr int kGlyphWidth = 5;
constexpr int kGlyphHeight = 7;

// True when the font has a glyph for c (digits, letters of either case, space, : . - / % ( ) +).
bool hud_has_glyph(char c);
// Draws text with its top-left corner at (x, y), each font pixel scale x scale image pixels,
// clipped to the image. Unknown characters draw as a box.
void draw_text(std::vector<uint8_t>& rgba, int width, int height, int x, int y, const std::string& text,
               int scale, const uint8_t color[4]);
// The HUD lines for this state, e.g. {"TICK 1200  T 1.200 S", "SPEED 54.0 KM/H  GEAR 3", "PLAYING"}.
std::vector<std::string> hud_lines(const World& world, const FrameOverlay& overlay);
// Draws the HUD lines on a dark translucent panel in the top-left corner.
void draw_hud(std::vector<uint8_t>& rgba, int width, int height, const World& world, const FrameOverlay& overlay);

// The legend: one line per debug colour / shape (a swatch of debug_scene.hpp's palette, then
// the text), on a dark panel in the bottom-left corner. Returns the panel's rectangle.
struct PixelRect {
  int x = 0, y = 0, width = 0, height = 0;
};
std::vector<std::string> legend_lines();
PixelRect draw_legend(std::vector<uint8_t>& rgba, int width, int height);

}  // namespace tunesim

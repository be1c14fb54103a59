#include "sim_server/render/hud.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>

namespace tunesim {

namespace {

struct Glyph {
  char c;
  std::array<uint8_t, kGlyphHeight> rows;  // bit 4 = leftmost column
};

// clang-format off
constexpr Glyph kFont[] = {
  {' ', {0b00000,0b00000,0b00000,0b00000,0b00000,0b00000,0b00000}},
  {'0', {0b01110,0b10001,0b10011,0b10101,0b11001,0b10001,0b01110}},
  {'1', {0b00100,0b01100,0b00100,0b00100,0b00100,0b00100,0b01110}},
  {'2', {0b01110,0b10001,0b00001,0b00010,0b00100,0b01000,0b11111}},
  {'3', {0b11111,0b00010,0b00100,0b00010,0b00001,0b10001,0b01110}},
  {'4', {0b00010,0b00110,0b01010,0b10010,0b11111,0b00010,0b00010}},
  {'5', {0b11111,0b10000,0b11110,0b00001,0b00001,0b10001,0b01110}},
  {'6', {0b00110,0b01000,0b10000,0b11110,0b10001,0b10001,0b01110}},
  {'7', {0b11111,0b00001,0b00010,0b00100,0b01000,0b01000,0b01000}},
  {'8', {0b01110,0b10001,0b10001,0b01110,0b10001,0b10001,0b01110}},
  {'9', {0b01110,0b10001,0b10001,0b01111,0b00001,0b00010,0b01100}},
  {'A', {0b01110,0b10001,0b10001,0b11111,0b10001,0b10001,0b10001}},
  {'B', {0b11110,0b10001,0b10001,0b11110,0b10001,0b10001,0b11110}},
  {'C', {0b01110,0b10001,0b10000,0b10000,0b10000,0b10001,0b01110}},
  {'D', {0b11100,0b10010,0b10001,0b10001,0b10001,0b10010,0b11100}},
  {'E', {0b11111,0b10000,0b10000,0b11110,0b10000,0b10000,0b11111}},
  {'F', {0b11111,0b10000,0b10000,0b11110,0b10000,0b10000,0b10000}},
  {'G', {0b01110,0b10001,0b10000,0b10111,0b10001,0b10001,0b01111}},
  {'H', {0b10001,0b10001,0b10001,0b11111,0b10001,0b10001,0b10001}},
  {'I', {0b01110,0b00100,0b00100,0b00100,0b00100,0b00100,0b01110}},
  {'J', {0b00111,0b00010,0b00010,0b00010,0b00010,0b10010,0b01100}},
  {'K', {0b10001,0b10010,0b10100,0b11000,0b10100,0b10010,0b10001}},
  {'L', {0b10000,0b10000,0b10000,0b10000,0b10000,0b10000,0b11111}},
  {'M', {0b10001,0b11011,0b10101,0b10101,0b10001,0b10001,0b10001}},
  {'N', {0b10001,0b10001,0b11001,0b10101,0b10011,0b10001,0b10001}},
  {'O', {0b01110,0b10001,0b10001,0b10001,0b10001,0b10001,0b01110}},
  {'P', {0b11110,0b10001,0b10001,0b11110,0b10000,0b10000,0b10000}},
  {'Q', {0b01110,0b10001,0b10001,0b10001,0b10101,0b10010,0b01101}},
  {'R', {0b11110,0b10001,0b10001,0b11110,0b10100,0b10010,0b10001}},
  {'S', {0b01111,0b10000,0b10000,0b01110,0b00001,0b00001,0b11110}},
  {'T', {0b11111,0b00100,0b00100,0b00100,0b00100,0b00100,0b00100}},
  {'U', {0b10001,0b10001,0b10001,0b10001,0b10001,0b10001,0b01110}},
  {'V', {0b10001,0b10001,0b10001,0b10001,0b10001,0b01010,0b00100}},
  {'W', {0b10001,0b10001,0b10001,0b10101,0b10101,0b10101,0b01010}},
  {'X', {0b10001,0b10001,0b01010,0b00100,0b01010,0b10001,0b10001}},
  {'Y', {0b10001,0b10001,0b10001,0b01010,0b00100,0b00100,0b00100}},
  {'Z', {0b11111,0b00001,0b00010,0b00100,0b01000,0b10000,0b11111}},
  {':', {0b00000,0b01100,0b01100,0b00000,0b01100,0b01100,0b00000}},
  {'.', {0b00000,0b00000,0b00000,0b00000,0b00000,0b01100,0b01100}},
  {'-', {0b00000,0b00000,0b00000,0b11111,0b00000,0b00000,0b00000}},
  {'+', {0b00000,0b00100,0b00100,0b11111,0b00100,0b00100,0b00000}},
  {'/', {0b00000,0b00001,0b00010,0b00100,0b01000,0b10000,0b00000}},
  {'%', {0b11000,0b11001,0b00010,0b00100,0b01000,0b10011,0b00011}},
  {'(', {0b00010,0b00100,0b01000,0b01000,0b01000,0b00100,0b00010}},
  {')', {0b01000,0b00100,0b00010,0b00010,0b00010,0b00100,0b01000}},
};
// clang-format on
constexpr std::array<uint8_t, kGlyphHeight> kUnknown = {0b11111, 0b10001, 0b10001, 0b10001,
                                                        0b10001, 0b10001, 0b11111};

const std::array<uint8_t, kGlyphHeight>* find_glyph(char c) {
  const char u = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  for (const Glyph& g : kFont)
    if (g.c == u) return &g.rows;
  return nullptr;
}

void blend_pixel(std::vector<uint8_t>& rgba, int width, int height, int x, int y, const uint8_t c[4]) {
  if (x < 0 || y < 0 || x >= width || y >= height) return;
  uint8_t* p = &rgba[(static_cast<size_t>(y) * width + x) * 4];
  const int a = c[3];
  for (int i = 0; i < 3; ++i) p[i] = static_cast<uint8_t>((c[i] * a + p[i] * (255 - a) + 127) / 255);
  p[3] = 255;
}

}  // namespace

bool hud_has_glyph(char c) { return find_glyph(c) != nullptr; }

void draw_text(std::vector<uint8_t>& rgba, int width, int height, int x, int y, const std::string& text,
               int scale, const uint8_t color[4]) {
  int pen = x;
  for (char c : text) {
    const auto* g = find_glyph(c);
    const auto& rows = g ? *g : kUnknown;
    for (int r = 0; r < kGlyphHeight; ++r)
      for (int col = 0; col < kGlyphWidth; ++col)
        if (rows[r] & (1u << (kGlyphWidth - 1 - col)))
          for (int dy = 0; dy < scale; ++dy)
            for (int dx = 0; dx < scale; ++dx)
              blend_pixel(rgba, width, height, pen + col * scale + dx, y + r * scale + dy, color);
    pen += (kGlyphWidth + 1) * scale;
  }
}

std::vector<std::string> hud_lines(const World& world, const FrameOverlay& overlay) {
  char line1[96], line2[96];
  const double t_s = static_cast<double>(world.tick) * world.params.tick_dt_s;
  std::snprintf(line1, sizeof line1, "TICK %llu  T %.3f S", static_cast<unsigned long long>(world.tick), t_s);
  const double kmh = world.car.chassis.velocity_m_per_s.norm() * 3.6;
  const int gear = world.car.drivetrain.gear;
  const std::string gear_text = gear < 0 ? "R" : gear == 0 ? "N" : std::to_string(gear);
  std::snprintf(line2, sizeof line2, "SPEED %.1f KM/H  GEAR %s%s", kmh, gear_text.c_str(),
                world.car.drivetrain.auto_gearbox ? " AUTO" : "");
  std::string mode = overlay.replaying ? "REPLAYING" : "PLAYING";
  if (overlay.paused) mode = overlay.replaying ? "REPLAYING PAUSED" : "PAUSED";
  return {line1, line2, mode};
}

void draw_hud(std::vector<uint8_t>& rgba, int width, int height, const World& world, const FrameOverlay& overlay) {
  const int scale = std::clamp(height / 180, 1, 5);
  const auto lines = hud_lines(world, overlay);
  const int margin = 2 * scale, line_h = (kGlyphHeight + 3) * scale;
  size_t longest = 0;
  for (const auto& l : lines) longest = std::max(longest, l.size());
  const int panel_w = static_cast<int>(longest) * (kGlyphWidth + 1) * scale + 2 * margin;
  const int panel_h = static_cast<int>(lines.size()) * line_h + 2 * margin - 2 * scale;
  const uint8_t panel[4] = {10, 4, 24, 150};
  for (int y = 0; y < panel_h; ++y)
    for (int x = 0; x < panel_w; ++x) blend_pixel(rgba, width, height, x, y, panel);
  const uint8_t text[4] = {235, 245, 255, 255};
  const uint8_t alert[4] = {255, 200, 60, 255};
  for (size_t i = 0; i < lines.size(); ++i) {
    const bool is_mode = i + 1 == lines.size() && (overlay.paused || overlay.replaying);
    draw_text(rgba, width, height, margin, margin + static_cast<int>(i) * line_h, lines[i], scale,
              is_mode ? alert : text);
  }
}

}  // namespace tunesim

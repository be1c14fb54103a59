#include "sim_server/render/hud.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "sim_server/render/debug_scene.hpp"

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
  std::vector<std::string> lines = {line1, line2, mode};
  if (world.car.counters.damper_clamp_hits > 0)
    lines.push_back("DAMPER CLAMP " + std::to_string(world.car.counters.damper_clamp_hits) + " TICKS");
  return lines;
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
  const uint8_t clamp[4] = {255, 60, 60, 255};
  for (size_t i = 0; i < lines.size(); ++i) {
    const bool is_mode = i == 2 && (overlay.paused || overlay.replaying);
    draw_text(rgba, width, height, margin, margin + static_cast<int>(i) * line_h, lines[i], scale,
              i == 3 ? clamp : is_mode ? alert : text);
  }
}

namespace {

struct LegendEntry {
  std::vector<Eigen::Vector4f> swatch;  // drawn side by side
  const char* text;
};

std::vector<LegendEntry> legend_entries() {
  using namespace debug_colors;
  const Eigen::Vector4f edge(0.10f, 0.95f, 1.0f, 1), kerb(0.85f, 0.12f, 0.18f, 1), white(0.92f, 0.92f, 0.92f, 1);
  const Eigen::Vector4f black(0.04f, 0.04f, 0.05f, 1), bump(1.0f, 0.62f, 0.15f, 1), contour(0.55f, 0.35f, 0.95f, 1);
  return {
      {{kExtended, kHalf, kCompressed}, "BAR: EXTENDED - COMPRESSED"},
      {{kGaugeRail, kGaugeTick}, "DARK BAR: TRAVEL  TICK: NOW"},
      {{kOutsideTravel}, "OUTSIDE TRAVEL (STOP)"},
      {{kContact}, "PIN: CONTACT AND NORMAL"},
      {{kContactSliding, kSlidingTyre}, "PIN / TYRE: SLIDING"},
      {{kClamp}, "DAMPER CLAMPED (SINCE RESET)"},
      {{kTrail, kTrailAirborne}, "TRAIL / AIRBORNE"},
      {{white}, "LINE ACROSS ROAD: EVERY 25 M"},
      {{black, white}, "CHEQUER: START"},
      {{edge, kerb}, "ROAD EDGE / KERB"},
      {{bump, contour}, "BUMP / 0.5 M CONTOURS"},
      {{kNose}, "NOSE"},
  };
}

}  // namespace

std::vector<std::string> legend_lines() {
  std::vector<std::string> out;
  for (const auto& e : legend_entries()) out.emplace_back(e.text);
  return out;
}

PixelRect draw_legend(std::vector<uint8_t>& rgba, int width, int height) {
  const int scale = std::clamp(height / 360, 1, 3);
  const auto entries = legend_entries();
  const int margin = 3 * scale, line_h = (kGlyphHeight + 3) * scale, cell = kGlyphHeight * scale;
  const int swatch_w = 3 * cell + 2 * scale;  // room for three swatches
  size_t longest = 0;
  for (const auto& e : entries) longest = std::max(longest, std::string(e.text).size());
  PixelRect r;
  r.width = std::min(width, static_cast<int>(longest) * (kGlyphWidth + 1) * scale + swatch_w + 3 * margin);
  r.height = std::min(height, static_cast<int>(entries.size()) * line_h + 2 * margin - 3 * scale);
  r.x = 0;
  r.y = height - r.height;
  const uint8_t panel[4] = {10, 4, 24, 190};
  for (int y = r.y; y < r.y + r.height; ++y)
    for (int x = r.x; x < r.x + r.width; ++x) blend_pixel(rgba, width, height, x, y, panel);
  const uint8_t text[4] = {235, 245, 255, 255};
  for (size_t i = 0; i < entries.size(); ++i) {
    const int y = r.y + margin + static_cast<int>(i) * line_h;
    int x = r.x + margin;
    for (const Eigen::Vector4f& c : entries[i].swatch) {
      const uint8_t px[4] = {static_cast<uint8_t>(std::lround(255 * c[0])), static_cast<uint8_t>(std::lround(255 * c[1])),
                             static_cast<uint8_t>(std::lround(255 * c[2])), 255};
      for (int dy = 0; dy < cell; ++dy)
        for (int dx = 0; dx < cell; ++dx) blend_pixel(rgba, width, height, x + dx, y + dy, px);
      x += cell + scale;
    }
    draw_text(rgba, width, height, r.x + margin + swatch_w + margin, y, entries[i].text, scale, text);
  }
  return r;
}

}  // namespace tunesim

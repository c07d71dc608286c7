#include "satstereo/draw/rgb_canvas.h"

#include <cctype>
#include <cstdint>

#include "satstereo/io/png_writer.h"

namespace satstereo {

namespace {

// Rows top to bottom; bit 2 is the left column.
const std::uint8_t* Glyph(char c) {
  static const std::uint8_t digits[10][5] = {{7, 5, 5, 5, 7}, {2, 6, 2, 2, 7}, {7, 1, 7, 4, 7}, {7, 1, 7, 1, 7},
                                             {5, 5, 7, 1, 1}, {7, 4, 7, 1, 7}, {7, 4, 7, 5, 7}, {7, 1, 1, 1, 1},
                                             {7, 5, 7, 5, 7}, {7, 5, 7, 1, 7}};
  static const std::uint8_t letters[26][5] = {
      {2, 5, 7, 5, 5}, {6, 5, 6, 5, 6}, {3, 4, 4, 4, 3}, {6, 5, 5, 5, 6}, {7, 4, 6, 4, 7}, {7, 4, 6, 4, 4},
      {3, 4, 5, 5, 3}, {5, 5, 7, 5, 5}, {7, 2, 2, 2, 7}, {1, 1, 1, 5, 2}, {5, 5, 6, 5, 5}, {4, 4, 4, 4, 7},
      {5, 7, 7, 5, 5}, {6, 5, 5, 5, 5}, {2, 5, 5, 5, 2}, {6, 5, 6, 4, 4}, {2, 5, 5, 6, 3}, {6, 5, 6, 5, 5},
      {3, 4, 2, 1, 6}, {7, 2, 2, 2, 2}, {5, 5, 5, 5, 7}, {5, 5, 5, 5, 2}, {5, 5, 7, 7, 5}, {5, 5, 2, 5, 5},
      {5, 5, 2, 2, 2}, {7, 1, 2, 4, 7}};
  static const std::uint8_t dot[5] = {0, 0, 0, 0, 2}, minus[5] = {0, 0, 7, 0, 0}, percent[5] = {5, 1, 2, 4, 5},
                            slash[5] = {1, 1, 2, 4, 4}, colon[5] = {0, 2, 0, 2, 0}, plus[5] = {0, 2, 7, 2, 0},
                            open[5] = {1, 2, 2, 2, 1}, close[5] = {4, 2, 2, 2, 4}, blank[5] = {0, 0, 0, 0, 0};
  if (c >= '0' && c <= '9') return digits[c - '0'];
  if (std::isalpha(static_cast<unsigned char>(c))) return letters[std::toupper(static_cast<unsigned char>(c)) - 'A'];
  switch (c) {
    case '.': return dot;
    case '-': return minus;
    case '%': return percent;
    case '/': return slash;
    case ':': return colon;
    case '+': return plus;
    case '(': return open;
    case ')': return close;
    default: return blank;
  }
}

}  // namespace

RgbCanvas::RgbCanvas(int width, int height, Rgb8 background)
    : r_(width, height, background[0]), g_(width, height, background[1]), b_(width, height, background[2]) {}

void RgbCanvas::Set(int x, int y, Rgb8 c) {
  if (x < 0 || y < 0 || x >= r_.width() || y >= r_.height()) return;
  r_(x, y) = c[0];
  g_(x, y) = c[1];
  b_(x, y) = c[2];
}

void RgbCanvas::FillRect(int x, int y, int w, int h, Rgb8 c) {
  for (int yy = y; yy < y + h; ++yy) {
    for (int xx = x; xx < x + w; ++xx) Set(xx, yy, c);
  }
}

void RgbCanvas::Text(int x, int y, const std::string& text, int scale, Rgb8 c) {
  for (const char ch : text) {
    const std::uint8_t* rows = Glyph(ch);
    for (int row = 0; row < 5; ++row) {
      for (int col = 0; col < 3; ++col) {
        if (rows[row] & (4 >> col)) FillRect(x + col * scale, y + row * scale, scale, scale, c);
      }
    }
    x += 4 * scale;
  }
}

void RgbCanvas::WritePng(const std::string& path) const {
  satstereo::WritePng(path, {r_.view(), g_.view(), b_.view()});
}

}  // namespace satstereo

# Figures for people: an RGB canvas with a built-in bitmap font (error maps, confusion matrices,
# previews) and the colours of the label codes. Uses io for the PNG it writes.
satstereo_add_module(draw
  SOURCES
    src/label_colors.cc
    src/rgb_canvas.cc
  PUBLIC_DEPS satstereo::core
  PRIVATE_DEPS satstereo::io)

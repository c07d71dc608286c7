#include "satstereo/mvs/fused_tile_file.h"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>

#include "satstereo/core/atomic_output.h"
#include "satstereo/core/error.h"

namespace satstereo {

namespace {

constexpr char kMagic[8] = {'S', 'S', 'F', 'U', 'S', 'E', 'D', '3'};
constexpr std::uint32_t kMaxKey = 4096;

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

struct Header {
  std::int32_t col0, row0, width, height;
  std::int64_t points_in, cells_valid, cells_filled, cells_from_neighbours, ground_points_dropped, cells_changed,
      cells_over_uncertainty;
  std::uint32_t key_bytes;
};

template <typename T>
void WriteImage(std::FILE* f, const Image<T>& image, bool* ok) {
  for (int y = 0; y < image.height(); ++y) {
    *ok = *ok && std::fwrite(&image(0, y), sizeof(T), static_cast<std::size_t>(image.width()), f) ==
                     static_cast<std::size_t>(image.width());
  }
}

template <typename T>
bool ReadImage(std::FILE* f, int width, int height, Image<T>* image) {
  if (image->width() != width || image->height() != height) image->Reset(width, height);
  for (int y = 0; y < height; ++y) {
    if (std::fread(&(*image)(0, y), sizeof(T), static_cast<std::size_t>(width), f) != static_cast<std::size_t>(width))
      return false;
  }
  return true;
}

template <typename T>
constexpr std::uint64_t PixelBytes(Image<T> FusedRasters::*) {
  return sizeof(T);
}
// The bytes of a cell in all eleven rasters.
constexpr std::uint64_t kCellBytes =
    PixelBytes(&FusedRasters::dsm) + PixelBytes(&FusedRasters::labels) + PixelBytes(&FusedRasters::count) +
    PixelBytes(&FusedRasters::pairs) + PixelBytes(&FusedRasters::mad) + PixelBytes(&FusedRasters::filled) +
    PixelBytes(&FusedRasters::ortho) + PixelBytes(&FusedRasters::bound68) + PixelBytes(&FusedRasters::bound90) +
    PixelBytes(&FusedRasters::change) + PixelBytes(&FusedRasters::base_to_height);

// Opens and checks the header; nullptr when it is not a fused tile.
File OpenHeader(const std::string& path, Header* h, std::string* key) {
  File f(std::fopen(path.c_str(), "rb"));
  if (!f) return nullptr;
  char magic[8];
  if (std::fread(magic, 1, 8, f.get()) != 8 || std::memcmp(magic, kMagic, 8) != 0) return nullptr;
  if (std::fread(h, sizeof(Header), 1, f.get()) != 1) return nullptr;
  if (h->width <= 0 || h->height <= 0 || h->width > 65536 || h->height > 65536 || h->key_bytes > kMaxKey)
    return nullptr;
  key->assign(h->key_bytes, '\0');
  if (h->key_bytes > 0 && std::fread(key->data(), 1, h->key_bytes, f.get()) != h->key_bytes) return nullptr;
  // The whole tile must be there: a truncated file is no tile (fusion makes it again).
  const long rasters = std::ftell(f.get());
  if (std::fseek(f.get(), 0, SEEK_END) != 0) return nullptr;
  const std::uint64_t bytes = static_cast<std::uint64_t>(std::ftell(f.get()) - rasters);
  if (bytes !=
          std::uint64_t{static_cast<std::uint32_t>(h->width)} * static_cast<std::uint32_t>(h->height) * kCellBytes ||
      std::fseek(f.get(), rasters, SEEK_SET) != 0) {
    return nullptr;
  }
  return f;
}

}  // namespace

void WriteFusedTileFile(const std::string& path, const FusedTileFile& tile) {
  const FusedRasters& r = tile.rasters;
  if (tile.key.size() > kMaxKey) throw Error(ErrorCategory::kInvalidInput, path + ": the tile's key is too long");
  const int w = r.dsm.width(), h = r.dsm.height();
  const auto check = [&](const auto& image, const char* name) {
    if (image.width() != w || image.height() != h) {
      throw Error(ErrorCategory::kInvalidInput, path + ": the " + name + " raster is not the DSM's size");
    }
  };
  check(r.labels, "labels");
  check(r.count, "count");
  check(r.pairs, "pairs");
  check(r.mad, "spread");
  check(r.filled, "filled");
  check(r.ortho, "ortho");
  check(r.bound68, "68 % bound");
  check(r.bound90, "90 % bound");
  check(r.change, "change");
  check(r.base_to_height, "base-to-height");
  AtomicOutput output(path);
  {
    File f(std::fopen(output.temp_path().c_str(), "wb"));
    if (!f) throw Error(ErrorCategory::kIo, path + ": cannot create");
    const Header h{r.col0,
                   r.row0,
                   r.dsm.width(),
                   r.dsm.height(),
                   tile.counts.points_in,
                   tile.counts.cells_valid,
                   tile.counts.cells_filled,
                   tile.counts.cells_from_neighbours,
                   tile.counts.ground_points_dropped,
                   tile.counts.cells_changed,
                   tile.counts.cells_over_uncertainty,
                   static_cast<std::uint32_t>(tile.key.size())};
    bool ok = std::fwrite(kMagic, 1, 8, f.get()) == 8 && std::fwrite(&h, sizeof(h), 1, f.get()) == 1 &&
              std::fwrite(tile.key.data(), 1, tile.key.size(), f.get()) == tile.key.size();
    WriteImage(f.get(), r.dsm, &ok);
    WriteImage(f.get(), r.labels, &ok);
    WriteImage(f.get(), r.count, &ok);
    WriteImage(f.get(), r.pairs, &ok);
    WriteImage(f.get(), r.mad, &ok);
    WriteImage(f.get(), r.filled, &ok);
    WriteImage(f.get(), r.ortho, &ok);
    WriteImage(f.get(), r.bound68, &ok);
    WriteImage(f.get(), r.bound90, &ok);
    WriteImage(f.get(), r.change, &ok);
    WriteImage(f.get(), r.base_to_height, &ok);
    ok = ok && std::fflush(f.get()) == 0;
    if (std::fclose(f.release()) != 0) ok = false;
    if (!ok) throw Error(ErrorCategory::kIo, path + ": writing failed (disk full?)");
  }
  output.Commit();
}

void ReadFusedTileFile(const std::string& path, FusedTileFile* tile) {
  Header h{};
  File f = OpenHeader(path, &h, &tile->key);
  if (!f) throw Error(ErrorCategory::kIo, path + ": missing, or not a fused tile of this satstereo");
  FusedRasters& r = tile->rasters;
  r.col0 = h.col0;
  r.row0 = h.row0;
  tile->counts = {
      h.points_in,     h.cells_valid,           h.cells_filled, h.cells_from_neighbours, h.ground_points_dropped,
      h.cells_changed, h.cells_over_uncertainty};
  const bool ok =
      ReadImage(f.get(), h.width, h.height, &r.dsm) && ReadImage(f.get(), h.width, h.height, &r.labels) &&
      ReadImage(f.get(), h.width, h.height, &r.count) && ReadImage(f.get(), h.width, h.height, &r.pairs) &&
      ReadImage(f.get(), h.width, h.height, &r.mad) && ReadImage(f.get(), h.width, h.height, &r.filled) &&
      ReadImage(f.get(), h.width, h.height, &r.ortho) && ReadImage(f.get(), h.width, h.height, &r.bound68) &&
      ReadImage(f.get(), h.width, h.height, &r.bound90) && ReadImage(f.get(), h.width, h.height, &r.change) &&
      ReadImage(f.get(), h.width, h.height, &r.base_to_height);
  if (!ok) throw Error(ErrorCategory::kIo, path + ": truncated fused tile");
}

FusedTileFile ReadFusedTileFile(const std::string& path) {
  FusedTileFile tile;
  ReadFusedTileFile(path, &tile);
  return tile;
}

FusedTileCounts ReadFusedTileCounts(const std::string& path) {
  Header h{};
  std::string key;
  if (!OpenHeader(path, &h, &key)) {
    throw Error(ErrorCategory::kIo, path + ": missing, or not a fused tile of this satstereo");
  }
  return {h.points_in,     h.cells_valid,           h.cells_filled, h.cells_from_neighbours, h.ground_points_dropped,
          h.cells_changed, h.cells_over_uncertainty};
}

std::string ReadFusedTileKey(const std::string& path) {
  Header h{};
  std::string key;
  return OpenHeader(path, &h, &key) ? key : std::string();
}

}  // namespace satstereo

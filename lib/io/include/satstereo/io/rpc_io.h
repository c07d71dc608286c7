#pragma once

#include <map>
#include <string>

#include "satstereo/rpc/rpc_model.h"

namespace satstereo {

// Builds an RpcModel from GDAL's RPC metadata items (LINE_OFF, ..., LINE_NUM_COEFF as 20 numbers):
// what NITF RPC00B, GeoTIFF RPC tags, .RPB and _RPC.TXT files give through GDAL. Throws
// Error(kMissingRpc) naming `source` and the missing key, Error(kInvalidInput) for a garbage number.
RpcModel RpcFromGdalMetadata(const std::map<std::string, std::string>& items, const std::string& source);

// The GDAL RPC metadata items of a model (for GeoTIFF RPC tags and GDAL's other writers).
std::map<std::string, std::string> RpcToGdalMetadata(const RpcModel& rpc);

// The model as the NITF RPC00B TRE stores it (what GDAL's NITF driver writes and reads back): line and
// sample offsets and scales and the height offset and scale as integers, latitude and longitude
// offsets and scales to 1e-4 degree, coefficients to 7 significant digits with a one-digit exponent
// (magnitudes below 1e-9 become 0), error estimates to 0.01 m (unknown, -1, becomes 0). A model fitted
// with RpcFitOptions::rpc00b_normalization keeps its offsets and scales exactly.
RpcModel RoundedForRpc00b(const RpcModel& rpc);

// The RPC of an image through GDAL (its RPC metadata domain). Throws Error(kMissingRpc) naming the
// image when it has none, Error(kIo) when it cannot be opened.
RpcModel ReadImageRpc(const std::string& image_path);

// Reads a stand-alone RPC file, recognizing its format from its content:
// - key: value text (IKONOS `_rpc.txt`, GDAL `_RPC.TXT`, PlanetScope, SkySat, WHU-TLC; units after the
//   values are allowed),
// - DigitalGlobe `.RPB` (`lineOffset = ...;`),
// - OSSIM keyword lists (`.geom`, polynomial format B, 0-based offsets),
// - Airbus DIMAP v2 `RPC_*.XML` (Pléiades, SPOT 6/7; 1-based offsets, converted; the Direct_Model is
//   kept as the localization starting point),
// - DigitalGlobe / Maxar product `.XML` (`<RPB>` block),
// - rpcm / Sat-NeRF JSON (`rpc` object with row_offset, col_num, ...).
// Throws Error(kIo) when the file cannot be read, Error(kMissingRpc) naming the file and the missing
// key, Error(kInvalidInput) for an unsupported format or a malformed value.
RpcModel ReadRpcFile(const std::string& path);

// The same on the file's text, already read; `source` names it in the errors.
RpcModel ParseRpcText(const std::string& text, const std::string& source);

// The RPC of an image, or of `rpc_file` instead when it is not empty (the CLI's --rpc FILE).
RpcModel ReadRpc(const std::string& image_path, const std::string& rpc_file);

// Writes a GDAL-style `_RPC.TXT` (readable by GDAL next to an image, and by ReadRpcFile), atomically.
void WriteRpcText(const std::string& path, const RpcModel& rpc);

}  // namespace satstereo

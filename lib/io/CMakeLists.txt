satstereo_add_module(io
  SOURCES
    src/dsm_surface.cc
    src/gdal_session.cc
    src/geotiff_writer.cc
    src/nitf_writer.cc
    src/image_metadata.cc
    src/image_metadata_json.cc
    src/json_file.cc
    src/las_writer.cc
    src/pixel_type.cc
    src/ply_writer.cc
    src/png_writer.cc
    src/raster_dataset.cc
    src/raster_warp.cc
    src/rpc_io.cc
  PUBLIC_DEPS satstereo::core satstereo::geo satstereo::rpc nlohmann_json::nlohmann_json
  PRIVATE_DEPS GDAL::GDAL)

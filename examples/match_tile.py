#!/usr/bin/env python3
"""Matches a tile of a rectified stereo pair and writes its disparity as a colour PNG.

    python3 examples/match_tile.py LEFT RIGHT OUT.png [--tile X Y W H] [--range DMIN DMAX]

The images are read with GDAL's Python bindings (any raster GDAL reads: band 1, 8 or 16 bits), the
tile is matched by satstereo.match with the pipeline's matcher (SgmOptions.satellite(): census 5 x 5,
MGM, a median), and the disparity is
written with GDAL's PNG driver, coloured from blue (near) to red (far), black where invalid. Nothing
is plotted: the script runs on servers and in the tests.
"""

import argparse
import sys
from typing import Any, Optional, Sequence

import numpy as np
import numpy.typing as npt
from osgeo import gdal  # type: ignore[import]  # GDAL's bindings ship no type stubs

import satstereo

gdal.UseExceptions()


def read(path: str, tile: Optional[Sequence[int]]) -> npt.NDArray[Any]:
    dataset = gdal.Open(path)  # kept while its band is read: a band outlives no dataset
    band = dataset.GetRasterBand(1)
    x, y, w, h = tile if tile else (0, 0, band.XSize, band.YSize)
    image: npt.NDArray[Any] = band.ReadAsArray(x, y, w, h)
    if image.dtype not in (np.uint8, np.uint16):
        sys.exit(f"{path}: {image.dtype} pixels; satstereo matches 8- or 16-bit images")
    return image


def colours(disparity: npt.NDArray[Any]) -> npt.NDArray[np.uint8]:
    valid = np.isfinite(disparity)
    rgb = np.zeros(disparity.shape + (3,), np.uint8)
    if valid.any():
        low, high = np.percentile(disparity[valid], [2, 98])
        t = np.clip((disparity - low) / max(high - low, 1e-6), 0, 1)
        rgb[..., 0] = np.where(valid, 255 * t, 0)
        rgb[..., 1] = np.where(valid, 255 * (1 - np.abs(2 * t - 1)), 0)
        rgb[..., 2] = np.where(valid, 255 * (1 - t), 0)
    return rgb


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    parser.add_argument("left")
    parser.add_argument("right")
    parser.add_argument("out")
    parser.add_argument("--tile", type=int, nargs=4, metavar=("X", "Y", "W", "H"))
    parser.add_argument("--range", type=int, nargs=2, default=(0, 63), metavar=("DMIN", "DMAX"))
    args = parser.parse_args()
    left, right = read(args.left, args.tile), read(args.right, args.tile)
    result = satstereo.match(left, right, satstereo.SgmOptions.satellite(), min_disparity=args.range[0],
                             max_disparity=args.range[1])
    rgb = colours(result["disparity"])
    memory = gdal.GetDriverByName("MEM").Create("", rgb.shape[1], rgb.shape[0], 3, gdal.GDT_Byte)
    for b in range(3):
        memory.GetRasterBand(b + 1).WriteArray(rgb[..., b])
    gdal.GetDriverByName("PNG").CreateCopy(args.out, memory)
    s = result["summary"]
    print(f"{args.out}: {s['width']} x {s['height']} px, {s['valid_pixels']} valid disparities "
          f"({100 * s['valid_pixels'] / (s['width'] * s['height']):.1f} %), {s['seconds']:.2f} s")


if __name__ == "__main__":
    main()

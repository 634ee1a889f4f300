#ifndef TROLLEY_MAP_SERVER_MAP_LOADER_H
#define TROLLEY_MAP_SERVER_MAP_LOADER_H

/// @file map_loader.h
/// Loads occupancy maps in ROS map_server format (a YAML description + a PGM/PPM image) into a
/// trolley::Grid, with map_server's semantics. No ROS: yaml-cpp and the standard library only.
///
/// YAML fields (as map_server):
/// - `image` (required): image file, relative to the YAML file's directory unless absolute.
///   Netpbm only: PGM (P2 ASCII, P5 binary) and PPM (P3, P6; converted to gray by averaging the
///   three channels, as map_server does), 8 or 16 bit.
/// - `resolution` (required): cell edge [m/cell], > 0.
/// - `origin` (required): [x, y, yaw], pose of the lower-left pixel's lower-left corner in the map
///   frame [m, m, rad].
/// - `occupied_thresh`, `free_thresh` (required): probabilities in [0, 1], free < occupied.
/// - `negate` (optional, default 0): 0/1 or false/true; when set, white means occupied.
/// - `mode` (optional, default trinary): trinary | scale | raw.
///
/// Per pixel with gray value g in [0, 255] (g = 255 - g when negated), p = (255 - g) / 255:
/// - trinary: p > occupied_thresh -> 100, p < free_thresh -> 0, otherwise -1 (unknown);
/// - scale: as trinary, but between the thresholds 1 + 98 (p - free) / (occupied - free);
/// - raw: the cell is g itself, stored in the int8 cell (values above 127 wrap, 255 -> -1),
///   exactly as map_server does.
/// The first image row is the TOP of the map: image row j becomes grid row height - 1 - j.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "trolley_common/grid.h"

namespace trolley
{

/// A map file that cannot be loaded. what() names the file and the offending field, e.g.
/// "maps/x.yaml: field 'resolution': must be a number > 0, got -1".
class MapLoadError : public std::runtime_error
{
public:
  MapLoadError(const std::string& file, const std::string& field, const std::string& reason);

  const std::string& file() const { return file_; }      ///< the YAML (or image) file
  const std::string& field() const { return field_; }    ///< the YAML field (or "image", "yaml")
  const std::string& reason() const { return reason_; }  ///< what is wrong with it

private:
  std::string file_;
  std::string field_;
  std::string reason_;
};

/// How pixel values become cell values (map_server's `mode`).
enum class MapMode
{
  kTrinary,  ///< free 0, occupied 100, unknown -1
  kScale,    ///< free 0, occupied 100, 1..99 between the thresholds
  kRaw       ///< the gray value itself
};

/// The contents of a map YAML file, validated.
struct MapMetadata
{
  std::string image;               ///< image path, resolved against the YAML's directory
  double resolution{ 0.05 };       ///< [m/cell]
  double origin_x{ 0.0 };          ///< [m]
  double origin_y{ 0.0 };          ///< [m]
  double origin_yaw{ 0.0 };        ///< [rad]
  bool negate{ false };            ///< white = occupied when true
  double occupied_thresh{ 0.65 };  ///< [0, 1]
  double free_thresh{ 0.196 };     ///< [0, 1]
  MapMode mode{ MapMode::kTrinary };

  /// Throws MapLoadError (with `file` as its file) naming the first bad field.
  void validate(const std::string& file) const;
};

/// A gray image as read from the file: row 0 is the TOP row, values 0 (black) .. 255 (white);
/// fractional for PPM (mean of the channels) and for maximum values other than 255.
struct GrayImage
{
  int width{ 0 };
  int height{ 0 };
  std::vector<float> pixels;  ///< width * height, row-major from the top

  float at(int col, int row) const { return pixels[static_cast<std::size_t>(row) * width + col]; }
};

/// Parses and validates a map YAML file without reading the image.
MapMetadata loadMapMetadata(const std::string& yaml_path);

/// Reads a Netpbm image (P2, P3, P5, P6; 8 or 16 bit), PPM averaged to gray, scaled to 0..255.
/// Throws MapLoadError with field "image" when the file is missing, unreadable or malformed.
GrayImage loadGrayImage(const std::string& image_path);

/// Applies map_server's pixel semantics (see the file comment) to an image.
Grid imageToGrid(const GrayImage& image, const MapMetadata& meta);

/// Loads a map_server-format map: YAML + image -> Grid (row 0 = bottom of the map).
/// Throws MapLoadError naming the file and the field on any problem.
Grid loadMap(const std::string& yaml_path);

/// Parses a mode name ("trinary", "scale", "raw"); returns false for anything else.
bool parseMapMode(const std::string& name, MapMode& mode);

}  // namespace trolley

#endif  // TROLLEY_MAP_SERVER_MAP_LOADER_H

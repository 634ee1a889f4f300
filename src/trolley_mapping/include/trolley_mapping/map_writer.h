#ifndef TROLLEY_MAPPING_MAP_WRITER_H
#define TROLLEY_MAPPING_MAP_WRITER_H

/// @file map_writer.h
/// Writes a trinary occupancy grid in map_server format, exactly as trolley_map_server loads it
/// (maps/README.md): `<base>.yaml` (image, resolution, origin, negate 0, occupied_thresh 0.65,
/// free_thresh 0.196, mode trinary) and a binary PGM `<base>.pgm` whose first row is the top of the
/// map, occupied 0, free 254, unknown 205 (p = 50/255 lies between the thresholds, as map_saver
/// writes it). Both files are written under temporary names and renamed once complete, so a
/// failure never leaves a partial map under the final name.

#include <stdexcept>
#include <string>

#include "trolley_common/grid.h"

namespace trolley_mapping
{

/// A map that could not be written; what() names the file and the reason.
class MapWriteError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// Writes `<base>.yaml` and `<base>.pgm` (`base` without extension, e.g. "maps/hall"). Cells >= 65
/// are occupied, 0..64 free (below 20: the values this package renders are 0, 100, -1), -1 unknown.
/// `comment` (may be empty) becomes the YAML's first line(s), prefixed with '#'.
/// Throws MapWriteError; nothing is left under the final names then.
void writeMap(const trolley::Grid& grid, const std::string& base, const std::string& comment = "");

}  // namespace trolley_mapping

#endif  // TROLLEY_MAPPING_MAP_WRITER_H

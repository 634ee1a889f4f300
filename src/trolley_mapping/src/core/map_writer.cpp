#include "trolley_mapping/map_writer.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

namespace trolley_mapping
{
namespace
{
std::string baseName(const std::string& path)
{
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

void writeFile(const std::string& path, const std::string& bytes)
{
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f)
    throw MapWriteError(path + ": cannot open for writing: " + std::strerror(errno));
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  f.close();
  if (!f)
    throw MapWriteError(path + ": write failed: " + std::strerror(errno));
}
}  // namespace

void writeMap(const trolley::Grid& grid, const std::string& base, const std::string& comment)
{
  if (base.empty())
    throw MapWriteError("map output name is empty");
  if (grid.empty() || grid.data.size() != static_cast<std::size_t>(grid.width) * grid.height)
    throw MapWriteError(base + ": the grid is empty or its data does not match width x height");
  if (!std::isfinite(grid.resolution) || grid.resolution <= 0.0 || !std::isfinite(grid.origin_x) ||
      !std::isfinite(grid.origin_y) || !std::isfinite(grid.origin_yaw))
    throw MapWriteError(base + ": the grid's resolution or origin is not finite");

  std::string pgm = "P5\n" + std::to_string(grid.width) + " " + std::to_string(grid.height) + "\n255\n";
  const std::size_t header = pgm.size();
  pgm.resize(header + grid.data.size());
  for (int row = 0; row < grid.height; ++row)
  {
    const int cy = grid.height - 1 - row;  // first image row = top of the map
    for (int cx = 0; cx < grid.width; ++cx)
    {
      const int v = grid.at(cx, cy);
      unsigned char g = 205;
      if (v >= 65)
        g = 0;
      else if (v >= 0 && v < 20)
        g = 254;
      pgm[header + static_cast<std::size_t>(row) * grid.width + cx] = static_cast<char>(g);
    }
  }

  std::ostringstream yaml;
  yaml.precision(10);
  if (!comment.empty())
  {
    std::istringstream lines(comment);
    std::string line;
    while (std::getline(lines, line))
      yaml << "# " << line << "\n";
  }
  yaml << "image: " << baseName(base) << ".pgm\n"
       << "resolution: " << grid.resolution << "\n"
       << "origin: [" << grid.origin_x << ", " << grid.origin_y << ", " << grid.origin_yaw << "]\n"
       << "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n";

  const std::string pgm_path = base + ".pgm", yaml_path = base + ".yaml";
  const std::string pgm_tmp = pgm_path + ".tmp", yaml_tmp = yaml_path + ".tmp";
  try
  {
    writeFile(pgm_tmp, pgm);
    writeFile(yaml_tmp, yaml.str());
  }
  catch (...)
  {
    std::remove(pgm_tmp.c_str());
    std::remove(yaml_tmp.c_str());
    throw;
  }
  // The image first: a YAML under the final name always points at a complete image.
  if (std::rename(pgm_tmp.c_str(), pgm_path.c_str()) != 0)
  {
    const std::string why = std::strerror(errno);
    std::remove(pgm_tmp.c_str());
    std::remove(yaml_tmp.c_str());
    throw MapWriteError(pgm_path + ": rename failed: " + why);
  }
  if (std::rename(yaml_tmp.c_str(), yaml_path.c_str()) != 0)
  {
    const std::string why = std::strerror(errno);
    std::remove(yaml_tmp.c_str());
    throw MapWriteError(yaml_path + ": rename failed: " + why);
  }
}

}  // namespace trolley_mapping

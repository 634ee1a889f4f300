#ifndef TROLLEY_MAPPING_YAML_PARAMS_H
#define TROLLEY_MAPPING_YAML_PARAMS_H

/// @file yaml_params.h
/// config/mapping.yaml -> MapperParams + ScanInputParams through the parameter table
/// (mapping_params.h), with a type check per key (no ROS).

#include <string>

#include "trolley_mapping/mapping_params.h"

namespace trolley_mapping
{

/// Reads every key of the table present in the YAML file (nested maps, keys joined by '/');
/// a value of the wrong type throws std::runtime_error naming the file and the key. Returns the
/// number of keys read. Validation is the caller's (MapperParams::validate()).
int loadMappingYaml(const std::string& path, MapperParams& p, ScanInputParams& in);

}  // namespace trolley_mapping

#endif  // TROLLEY_MAPPING_YAML_PARAMS_H

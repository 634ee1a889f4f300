#ifndef TROLLEY_MAPPING_YAML_PARAMS_H
#define TROLLEY_MAPPING_YAML_PARAMS_H

/// @file yaml_params.h
/// config/mapping.yaml -> MapperParams + ScanInputParams through the parameter table
/// (mapping_params.h, trolley::ParamTable), with a type and bounds check per key (no ROS).

#include <string>

#include "trolley_mapping/mapping_params.h"

namespace trolley_mapping
{

/// Reads every key of the YAML file (nested maps, keys joined by '/'; under `mapping:` when the
/// file has it) through mappingParamTable(): an unknown key, a value of the wrong type or out of
/// its bounds throws std::runtime_error naming the file and the key. Returns the number of keys
/// read. The cross checks are MapperParams::validate()'s (the caller's).
int loadMappingYaml(const std::string& path, MapperParams& p, ScanInputParams& in);

}  // namespace trolley_mapping

#endif  // TROLLEY_MAPPING_YAML_PARAMS_H

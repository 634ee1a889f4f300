#ifndef TROLLEY_LOCALIZATION_LOCALIZER_PARAMS_H
#define TROLLEY_LOCALIZATION_LOCALIZER_PARAMS_H

/// @file localizer_params.h
/// The parameter table of the localizer core (no ROS): every key of config/localization.yaml that
/// fills LocalizerParams, with its unit, doc and bounds (trolley_common/param_table.h). The nodelet
/// reads it with trolley::loadParams(); the drift test checks it against the YAML. The struct
/// initialisers are the defaults; LocalizerParams::validate() adds the checks across keys
/// (max_particles >= min_particles, z_max > z_min, ...). Two keys are not here because their core
/// type is not a table type: matcher/loss (an enum) and scan/rings (integers), in the nodelet's
/// NodeSettings (src/nodelet/node_settings.h).

#include "trolley_common/param_table.h"
#include "trolley_localization/localizer.h"

namespace trolley
{
namespace localization
{

/// The table of LocalizerParams (keys as in config/localization.yaml: "filter/min_particles", ...).
const ParamTable<LocalizerParams>& localizerParamTable();

}  // namespace localization
}  // namespace trolley

#endif  // TROLLEY_LOCALIZATION_LOCALIZER_PARAMS_H

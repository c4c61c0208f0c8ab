// Which view cells a run or a map has: latent (the posterior's mean, matched by cosine distance)
// or template (RatSLAM's pixel templates). Its names are the config's and map.json's.
#pragma once

#include "latentslam/util/config.h"

namespace lslam {

enum class ViewCellKind { kLatent, kTemplate };
inline const config::Names<ViewCellKind> kViewCellKindNames = {{ViewCellKind::kLatent, "latent"},
                                                               {ViewCellKind::kTemplate, "template"}};
inline const char* Name(ViewCellKind kind) { return config::NameOf(kind, kViewCellKindNames); }

}  // namespace lslam

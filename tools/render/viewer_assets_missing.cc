// Built instead of the generated viewer assets when npm was not found at
// configure time: the binary then says it cannot write HTML viewers.
#include "tools/render/viewer_assets.h"

namespace vantage::render_internal {

bool ViewerAssetsBuilt() { return false; }
std::string ViewerScript() { return ""; }
std::string ViewerTemplate() { return ""; }

}  // namespace vantage::render_internal

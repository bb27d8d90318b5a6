// The HTML viewer's page template and bundled script (three.js and
// tools/viewer/src/viewer.js), compiled into the binary from a file that
// tools/viewer/embed.js generates at build time; a stand-in without them
// when npm was not found (viewer_assets_missing.cc).
#pragma once

#include <string>

namespace vantage::render_internal {

bool ViewerAssetsBuilt();
std::string ViewerScript();    // minified JavaScript, plain ASCII
std::string ViewerTemplate();  // HTML with <!--VANTAGE_...--> markers

}  // namespace vantage::render_internal

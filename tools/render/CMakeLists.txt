# Pictures of clouds and reconstructions: software-rendered PNGs and
# histograms (OpenCV drawing and PNG encoding) and the self-contained HTML
# viewer (three.js from npm, bundled by esbuild at build time and compiled
# into the binary). node_modules lives in the build folder, never in the
# source tree; without npm the library builds without the viewer.
set(VANTAGE_VIEWER_SOURCE ${PROJECT_SOURCE_DIR}/tools/viewer)
set(VANTAGE_VIEWER_BUILD ${CMAKE_BINARY_DIR}/viewer)
find_program(VANTAGE_NPM npm)
find_program(VANTAGE_NODE node)

if(VANTAGE_NPM AND VANTAGE_NODE)
  file(MAKE_DIRECTORY ${VANTAGE_VIEWER_BUILD})
  # `npm ci` installs exactly the lockfile's versions; it runs again only
  # when package.json or the lockfile change.
  set(npm_stamp ${VANTAGE_VIEWER_BUILD}/npm-ci.stamp)
  add_custom_command(OUTPUT ${npm_stamp}
    COMMAND ${CMAKE_COMMAND} -E copy ${VANTAGE_VIEWER_SOURCE}/package.json
            ${VANTAGE_VIEWER_SOURCE}/package-lock.json ${VANTAGE_VIEWER_BUILD}
    COMMAND ${VANTAGE_NPM} ci --no-audit --no-fund --loglevel=error
    COMMAND ${CMAKE_COMMAND} -E touch ${npm_stamp}
    WORKING_DIRECTORY ${VANTAGE_VIEWER_BUILD}
    DEPENDS ${VANTAGE_VIEWER_SOURCE}/package.json
            ${VANTAGE_VIEWER_SOURCE}/package-lock.json
    COMMENT "npm ci: three.js, esbuild, playwright-core into ${VANTAGE_VIEWER_BUILD}"
    VERBATIM)
  # The page script is bundled from a copy beside node_modules, where
  # esbuild resolves 'three'.
  set(bundle ${VANTAGE_VIEWER_BUILD}/viewer.bundle.js)
  add_custom_command(OUTPUT ${bundle}
    COMMAND ${CMAKE_COMMAND} -E copy ${VANTAGE_VIEWER_SOURCE}/src/viewer.js
            ${VANTAGE_VIEWER_BUILD}/src/viewer.js
    COMMAND node_modules/.bin/esbuild src/viewer.js
            --bundle --format=iife --minify --target=es2020
            --log-level=warning --outfile=${bundle}
    WORKING_DIRECTORY ${VANTAGE_VIEWER_BUILD}
    DEPENDS ${npm_stamp} ${VANTAGE_VIEWER_SOURCE}/src/viewer.js
    COMMENT "esbuild: the HTML viewer's script"
    VERBATIM)
  set(assets_cc ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cc)
  add_custom_command(OUTPUT ${assets_cc}
    COMMAND ${VANTAGE_NODE} ${VANTAGE_VIEWER_SOURCE}/embed.js ${bundle}
            ${VANTAGE_VIEWER_SOURCE}/template.html ${assets_cc}
    DEPENDS ${bundle} ${VANTAGE_VIEWER_SOURCE}/embed.js
            ${VANTAGE_VIEWER_SOURCE}/template.html
    COMMENT "Embedding the HTML viewer in the binary"
    VERBATIM)
  set(VANTAGE_HAVE_VIEWER ON CACHE INTERNAL "The HTML viewer is built")
else()
  message(WARNING "npm or node not found: vantage is built without the "
                  "HTML viewer (install nodejs and npm, or run tools/setup)")
  set(assets_cc viewer_assets_missing.cc)
  set(VANTAGE_HAVE_VIEWER OFF CACHE INTERNAL "The HTML viewer is built")
endif()

add_library(vantage_render
  height_colour.cc
  histogram_plot.cc
  html_viewer.cc
  png_file.cc
  render_view.cc
  scene_frame.cc
  scene_render.cc
  surface_fill.cc
  ${assets_cc})
target_include_directories(vantage_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_render
  PUBLIC vantage_io vantage_model vantage_base opencv_core
  PRIVATE opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)

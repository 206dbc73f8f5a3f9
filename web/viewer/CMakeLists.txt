# The 3D replay page (`boogie view`): src/main.js and three.js bundled by esbuild into one ES
# module in the build tree, with index.html and style.css. three.js and esbuild come from npm
# (package-lock.json), installed into node_modules/ by tools/scripts/install-deps.sh.
find_program(BOOGIE_NODE node)
if(NOT BOOGIE_NODE)
  message(FATAL_ERROR "Node.js (node) is missing, needed to bundle the 3D replay page: run bash tools/scripts/install-deps.sh")
endif()
foreach(package three esbuild)
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/${package}/package.json)
    message(FATAL_ERROR "web/viewer/node_modules is missing ${package} (the 3D replay page's npm packages): run bash tools/scripts/install-deps.sh")
  endif()
endforeach()

set(dist ${CMAKE_CURRENT_BINARY_DIR}/dist)
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.js)
add_custom_command(
  OUTPUT ${dist}/viewer.js ${dist}/index.html ${dist}/style.css
  COMMAND ${BOOGIE_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs ${dist}
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  DEPENDS build.mjs index.html style.css package-lock.json ${sources}
  COMMENT "esbuild: the 3D replay page (web/viewer)"
  VERBATIM)
add_custom_target(boogie_viewer ALL DEPENDS ${dist}/viewer.js ${dist}/index.html ${dist}/style.css)
# Where `boogie view` finds the page (tools/boogie/CMakeLists.txt).
set(BOOGIE_VIEWER_DIR ${dist} PARENT_SCOPE)

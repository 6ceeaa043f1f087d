# The layer map of docs/architecture.md, enforced at configure time: every sbnav library and
# executable gets its layer from the folder it is defined in, and a target that links a target
# of a layer it may not depend on fails the configuration, naming both.
#
#   0 base        idl/, common/
#   1 cores       components/*/core, sim/core, drivers/*/core, drivers/io, drivers/beacon_packet,
#                 recorder/storage, recorder/mcap, recorder/schema, render/
#   2 runtime     components/runtime/
#   3 components  components/*/component, drivers/*/component and drivers/<device>'s *_component
#                 targets, sim/component, sim/emulators/,
#                 recorder/dds, recorder/component
#   4 tools       cli/
#
# May depend on: base nothing but base; cores base and cores; the runtime base and runtime
# (never a core: it imports only the messages); components everything below them and the
# components of their own subsystem (recorder/component on recorder/dds), never another
# subsystem's component; tools everything. Tests, fuzzers and tools/ are outside the map.

function(sbnav_layer_of dir name out_layer out_system)
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${dir})
  set(layer "")
  set(system "")
  if(rel MATCHES "^drivers/([^/]+)" AND name MATCHES "_component$")
    # A device folder defines its core and its component side by side (drivers/README.md).
    set(layer 3)
    set(system "drivers/${CMAKE_MATCH_1}")
  elseif(rel MATCHES "^(idl|common)(/|$)")
    set(layer 0)
  elseif(rel MATCHES "^components/runtime(/|$)")
    set(layer 2)
  elseif(rel MATCHES "^components/([^/]+)/core(/|$)")
    set(layer 1)
  elseif(rel MATCHES "^components/([^/]+)/component(/|$)")
    set(layer 3)
    set(system "components/${CMAKE_MATCH_1}")
  elseif(rel MATCHES "^sim/core(/|$)")
    set(layer 1)
  elseif(rel MATCHES "^sim/(component|emulators)(/|$)")
    set(layer 3)
    set(system "sim")
  elseif(rel MATCHES "^drivers/([^/]+)/component(/|$)")
    set(layer 3)
    set(system "drivers/${CMAKE_MATCH_1}")
  elseif(rel MATCHES "^drivers(/|$)")
    set(layer 1)
  elseif(rel MATCHES "^recorder/(storage|mcap|schema)(/|$)")
    set(layer 1)
  elseif(rel MATCHES "^recorder(/|$)")
    set(layer 3)
    set(system "recorder")
  elseif(rel MATCHES "^render(/|$)")
    set(layer 1)
  elseif(rel MATCHES "^cli(/|$)")
    set(layer 4)
  endif()
  set(${out_layer} "${layer}" PARENT_SCOPE)
  set(${out_system} "${system}" PARENT_SCOPE)
endfunction()

# The folder a target belongs to: its SBNAV_FOLDER property (a target defined in a parent's
# CMakeLists for a subfolder, such as the header-only bag storage), else where it is defined.
function(sbnav_target_folder t out)
  get_target_property(f ${t} SBNAV_FOLDER)
  if(NOT f)
    get_target_property(f ${t} SOURCE_DIR)
  endif()
  set(${out} ${f} PARENT_SCOPE)
endfunction()

function(sbnav_collect_targets dir out)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub IN LISTS subdirs)
    sbnav_collect_targets(${sub} more)
    list(APPEND targets ${more})
  endforeach()
  set(${out} ${targets} PARENT_SCOPE)
endfunction()

function(sbnav_check_layers)
  set(names base cores runtime components tools)
  sbnav_collect_targets(${PROJECT_SOURCE_DIR} all)
  set(errors "")
  foreach(t IN LISTS all)
    get_target_property(type ${t} TYPE)
    if(type STREQUAL "UTILITY")
      continue()
    endif()
    sbnav_target_folder(${t} dir)
    sbnav_layer_of(${dir} ${t} layer system)
    if(layer STREQUAL "")
      continue()
    endif()
    get_target_property(deps ${t} LINK_LIBRARIES)
    get_target_property(ideps ${t} INTERFACE_LINK_LIBRARIES)
    set(all_deps ${deps} ${ideps})
    list(REMOVE_DUPLICATES all_deps)
    foreach(d IN LISTS all_deps)
      if(NOT TARGET ${d} OR d MATCHES "::")
        continue()
      endif()
      get_target_property(imported ${d} IMPORTED)
      if(imported)
        continue()  # Fast DDS, OpenCV...
      endif()
      sbnav_target_folder(${d} ddir)
      sbnav_layer_of(${ddir} ${d} dlayer dsystem)
      if(dlayer STREQUAL "")
        continue()
      endif()
      set(ok TRUE)
      if(dlayer GREATER layer)
        set(ok FALSE)
      elseif(layer EQUAL 2 AND dlayer EQUAL 1)
        set(ok FALSE)  # the runtime imports the messages only, never a core
      elseif(layer EQUAL 3 AND dlayer EQUAL 3 AND NOT system STREQUAL dsystem)
        set(ok FALSE)  # components meet on topics, never by linking each other
      endif()
      if(NOT ok)
        list(GET names ${layer} lname)
        list(GET names ${dlayer} dname)
        string(APPEND errors "\n  ${t} (${lname}, ${dir}) links ${d} (${dname}, ${ddir})")
      endif()
    endforeach()
  endforeach()
  if(errors)
    message(FATAL_ERROR "sbnav layer map broken (docs/architecture.md):${errors}")
  endif()
endfunction()

# Included by the install step of cmake/Package.cmake: the Debian copyright file and the
# changelog, in SBNAV_DOC_DIR. Inputs: SBNAV_SOURCE_DIR, SBNAV_VERSION_TXT, SBNAV_FASTDDS_PREFIX.
file(STRINGS "${SBNAV_VERSION_TXT}" version LIMIT_COUNT 1)
file(MAKE_DIRECTORY "${SBNAV_DOC_DIR}")

# copyright: sbnav's stanza, then, when the Release Fast DDS is bundled, Debian's own copyright
# file of the fastdds source package it was rebuilt from (Apache-2.0 asks for its notice).
set(text "Format: https://www.debian.org/doc/packaging-manuals/copyright-format/1.0/
Upstream-Name: sbnav
Comment: sbnav's repository does not name a licence yet; until it does, this package is for
 the project's own vehicles and tests. The bundled Fast DDS (usr/lib/sbnav) is under
 Apache-2.0; its copyright file, Debian's, follows.

Files: *
Copyright: the sbnav developers
License: none-yet
 The sbnav repository has not chosen a licence yet.
")
if(SBNAV_FASTDDS_PREFIX)
  set(fastdds "")
  file(GLOB debian_tar "${SBNAV_FASTDDS_PREFIX}/../build-fastdds/src/fastdds_*.debian.tar.xz")
  if(debian_tar)
    list(GET debian_tar 0 t)
    execute_process(COMMAND tar -xJOf "${t}" debian/copyright OUTPUT_VARIABLE fastdds RESULT_VARIABLE rc)
    if(NOT rc EQUAL 0)
      set(fastdds "")
    endif()
  endif()
  if(fastdds STREQUAL "" AND EXISTS /usr/share/doc/libfastrtps2.9/copyright)
    file(READ /usr/share/doc/libfastrtps2.9/copyright fastdds)
  endif()
  if(fastdds STREQUAL "")
    message(FATAL_ERROR "package: the bundled Fast DDS's copyright file was not found (tried the "
                        "source package in ${SBNAV_FASTDDS_PREFIX}/../build-fastdds/src and "
                        "/usr/share/doc/libfastrtps2.9/copyright)")
  endif()
  string(REGEX REPLACE "^Format:[^\n]*\n" "" fastdds "${fastdds}")
  string(REPLACE "\nFiles: " "\nFiles: usr/lib/sbnav/* (Fast DDS) " fastdds "\n${fastdds}")
  string(APPEND text "\n# Fast DDS 2.9.1, rebuilt in Release from Debian's source package (usr/lib/sbnav):\n${fastdds}")
endif()
file(WRITE "${SBNAV_DOC_DIR}/copyright" "${text}")

# changelog.gz (a native package: the version has no Debian revision): one entry for this
# build, dated by its commit (reproducible).
execute_process(COMMAND git -C "${SBNAV_SOURCE_DIR}" show -s --format=%cD HEAD
                OUTPUT_VARIABLE date OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc ERROR_QUIET)
if(NOT rc EQUAL 0 OR date STREQUAL "")
  set(date "Thu, 01 Jan 1970 00:00:00 +0000")
endif()
execute_process(COMMAND git -C "${SBNAV_SOURCE_DIR}" rev-parse HEAD
                OUTPUT_VARIABLE commit OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
file(WRITE "${SBNAV_DOC_DIR}/changelog" "sbnav (${version}) unstable; urgency=medium

  * Built from the sbnav repository at commit
    ${commit}.

 -- sbnav developers <sbnav@example.org>  ${date}
")
execute_process(COMMAND gzip -9nf "${SBNAV_DOC_DIR}/changelog" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "package: gzip of the changelog failed")
endif()

# sbnav's optional DDS-Security profile (see docs/security.md): the identity of a participant
# from $SBNAV_SECURITY_DIR, the Fast DDS security properties, and a diagnosis of the identity
# files when Fast DDS refuses a participant. sbnav_runtime_dds uses it in runtime::dds::Participant.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(tinyxml2 REQUIRED)
add_library(sbnav_runtime_dds_security src/security.cpp)
target_include_directories(sbnav_runtime_dds_security PUBLIC include)
target_link_libraries(sbnav_runtime_dds_security PUBLIC fastrtps
                      PRIVATE OpenSSL::Crypto tinyxml2::tinyxml2 sbnav_warnings)
set_target_properties(sbnav_runtime_dds_security PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(sbnav_runtime_dds PRIVATE sbnav_runtime_dds_security)

# Issue 7 items 3-4: the `secure` profile (deploy/security/make-keystore.sh). Every test makes its keystore in a
# temporary folder and runs in a network namespace of its own with only loopback (root; without it the test
# fails, or skips under TT_ALLOW_SKIP), so a capture on lo sees only that test's traffic. Domain ids 130..139,
# and 161 (heal).
add_executable(tt_security_probe security_probe.cpp)
target_link_libraries(tt_security_probe PRIVATE tt::dds tt::cli nlohmann_json::nlohmann_json)
tt_warnings(tt_security_probe)

set(_tt_security_script ${CMAKE_CURRENT_SOURCE_DIR}/security_test.sh)
set(_tt_security_bin $<TARGET_FILE_DIR:tt-launch>)

# name -> case of security_test.sh -> domain id
set(_tt_security_cases
    "KeystoreIsSignedPrivateAndIdempotent:keystore:130"
    "SecurityPluginsAreBuiltInAndRejectABogusCertificate:builtin:131"
    "Eq31LoopSucceedsWithSecureProfile:loop:132"
    "ParticipantWithoutCertificateGetsNoCommandToRig:unauthenticated:133"
    "ParticipantFromAnotherCaGetsNoCommandToRig:foreign_ca:134"
    "ParticipantWithoutWritePermissionGetsNoCommandToRig:unpermitted:135"
    "WireCarriesNoClearTextTopicTypeOrFieldWithSecureProfile:wire:136"
    "StarvedReaderIsRecreatedWithSecureProfileOnly:heal:161")
foreach(_case IN LISTS _tt_security_cases)
  string(REPLACE ":" ";" _parts "${_case}")
  list(GET _parts 0 _name)
  list(GET _parts 1 _what)
  list(GET _parts 2 _domain)
  add_test(NAME security.${_name}
           COMMAND ${_tt_security_script} ${_what} ${_tt_security_bin} ${PROJECT_SOURCE_DIR} ${_domain})
  if(_what STREQUAL "keystore")
    set_tests_properties(security.${_name} PROPERTIES LABELS "unit" TIMEOUT 120)
  else()
    set_tests_properties(security.${_name} PROPERTIES LABELS "dds;slow" TIMEOUT 240)
    tt_allow_skip(security.${_name})
  endif()
endforeach()

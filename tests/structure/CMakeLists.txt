# Claims about the structure of the code and the docs, as tests.
if(EXISTS /usr/bin/python3)
  # every #include of src/ points down the pipeline, and the check fails on a wrong-way one
  add_test(NAME Structure.IncludesPointDownThePipeline
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/layers_test.py
                   ${PROJECT_SOURCE_DIR}/tools/check_layers.py ${PROJECT_SOURCE_DIR}/src)
  set_tests_properties(Structure.IncludesPointDownThePipeline PROPERTIES LABELS unit TIMEOUT 60)
endif()

# every C++ source is clang-formatted (.clang-format)
find_program(RAMPMERGE_CLANG_FORMAT clang-format)
if(RAMPMERGE_CLANG_FORMAT)
  file(GLOB_RECURSE formatted CONFIGURE_DEPENDS
       ${PROJECT_SOURCE_DIR}/src/*.cpp ${PROJECT_SOURCE_DIR}/src/*.hpp
       ${PROJECT_SOURCE_DIR}/tests/*.cpp ${PROJECT_SOURCE_DIR}/tests/*.hpp
       ${PROJECT_SOURCE_DIR}/bench/*.cpp ${PROJECT_SOURCE_DIR}/bench/*.hpp)
  add_test(NAME Structure.SourcesAreClangFormatted
           COMMAND ${RAMPMERGE_CLANG_FORMAT} --dry-run --Werror ${formatted})
  set_tests_properties(Structure.SourcesAreClangFormatted PROPERTIES LABELS unit TIMEOUT 120)
endif()

# cmake --install gives a package another project finds, links and runs (it steps an episode)
add_test(NAME Structure.AnInstalledPackageBuildsAConsumer
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(Structure.AnInstalledPackageBuildsAConsumer PROPERTIES
                     LABELS sumo TIMEOUT 300 ENVIRONMENT "SUMO_HOME=/usr/share/sumo")

if(EXISTS /usr/bin/python3)
  # every relative link of README.md and docs/ resolves, and the check catches a broken one
  add_test(NAME Structure.DocLinksResolve
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/links_test.py
                   ${PROJECT_SOURCE_DIR}/tools/check_links.py ${PROJECT_SOURCE_DIR})
  set_tests_properties(Structure.DocLinksResolve PROPERTIES LABELS unit TIMEOUT 60)
  # every CI of README.md and docs/ that lists its seeds' values is the Student-t CI of them
  add_test(NAME Structure.DocConfidenceIntervalsAgreeWithTheirSeeds
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cis_test.py
                   ${PROJECT_SOURCE_DIR}/tools/check_cis.py ${PROJECT_SOURCE_DIR})
  set_tests_properties(Structure.DocConfidenceIntervalsAgreeWithTheirSeeds PROPERTIES LABELS unit
                       TIMEOUT 60)
endif()

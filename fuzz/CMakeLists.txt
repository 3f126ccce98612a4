# Fuzzing: the harness (what each target does with an input, also replayed by the regression
# tests in every build) and, with -DHFDRACO_FUZZ=ON (clang), the libFuzzer executables and
# the seed maker. fuzz/README.md tells how to run them; scripts/fuzz.sh is the CI step.
add_library(hfdraco_fuzz_harness STATIC
  harness_decode.cc
  harness_headers.cc
  harness_mask.cc
  harness_tarp.cc
  harness_gltf.cc
)
target_include_directories(hfdraco_fuzz_harness PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hfdraco_fuzz_harness PUBLIC hfdraco_gltf_pipeline hfdraco hfcore)
hfdraco_target_defaults(hfdraco_fuzz_harness)

if(HFDRACO_FUZZ)
  # fuzz_<target> runs Run<Function> of harness.h.
  foreach(pair decode:RunDecode headers:RunHeaders mask:RunMask tarp:RunTarp
               gltf_expand:RunGltfExpand)
    string(REPLACE ":" ";" parts ${pair})
    list(GET parts 0 target)
    list(GET parts 1 function)
    add_executable(fuzz_${target} fuzz_main.cc)
    target_compile_definitions(fuzz_${target} PRIVATE HFDRACO_FUZZ_RUN=${function})
    target_link_libraries(fuzz_${target} PRIVATE hfdraco_fuzz_harness)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
    hfdraco_target_defaults(fuzz_${target})
  endforeach()
endif()

# Splits encoder outputs (.drc) into seeds for every target (scripts/fuzz_seeds.sh); built
# with the tools, so that any build's bin/ can make the seeds.
if(HFDRACO_BUILD_TOOLS)
  add_executable(hfdraco_fuzz_seeds make_seeds.cc)
  target_link_libraries(hfdraco_fuzz_seeds PRIVATE hfdraco)
  hfdraco_target_defaults(hfdraco_fuzz_seeds)
endif()

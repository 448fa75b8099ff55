# Sourced by tools/demo, tools/test and tools/regen-goldens: how they configure
# their build trees, in one place so that they share build/release.
# Unity builds (CMAKE_UNITY_BUILD: each target's sources compiled in batches
# of 8 as one file) because these scripts run from a cold start on fresh
# machines, where header parsing is most of the build (docs/testing.md
# "Build time"). A developer's own tree may leave it off; both must compile.

# configure_release: build/release, Release, warnings as errors.
configure_release() {
  cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release -DBWS_WERROR=ON -DCMAKE_UNITY_BUILD=ON >/dev/null
}

# configure_sanitized: build/asan, AddressSanitizer + UndefinedBehaviorSanitizer.
# -O1 -g1: half the compile time of RelWithDebInfo's -O2 -g (measured per
# file: training.cpp 48.7 -> 23.8 s, simulate.cpp 32.3 -> 16.1 s), and line
# tables are all a sanitizer report needs for file:line stacks.
configure_sanitized() {
  cmake -S . -B build/asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBWS_WERROR=ON -DCMAKE_UNITY_BUILD=ON \
        -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
        -DBWS_SANITIZE=ON -DBWS_BUILD_BENCH=OFF >/dev/null
}

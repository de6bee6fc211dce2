// The translation unit that builds the tests' precompiled headers (tests/CMakeLists.txt): it has no code.

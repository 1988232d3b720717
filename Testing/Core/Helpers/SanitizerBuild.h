/**
 * @file SanitizerBuild.h
 * @brief Defines FOLDREMOVAL_SANITIZED when this file is compiled with AddressSanitizer (GCC
 * or Clang), so that a test's speed check can be skipped there: instrumented code runs
 * several times slower (Scripts/run-sanitizers.sh, Scripts/run-fuzzers.sh).
 */
#ifndef FoldRemoval_SanitizerBuild_h
#define FoldRemoval_SanitizerBuild_h

#if defined(__SANITIZE_ADDRESS__)
#define FOLDREMOVAL_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FOLDREMOVAL_SANITIZED 1
#endif
#endif

#endif

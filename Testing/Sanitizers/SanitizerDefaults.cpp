// Sanitizer options compiled into our own executables (unit tests, fuzzers) when
// FOLDREMOVAL_SANITIZE is set; ASAN_OPTIONS / UBSAN_OPTIONS / LSAN_OPTIONS in the environment
// still override them. Leak detection is on here: these executables load no Python or Qt,
// so every leak they report is one of ours (or of VTK's / CHOLMOD's, see lsan.supp).
// See CMake/FoldRemovalSanitizers.cmake for the options of the ParaView executables.

#define FOLDREMOVAL_SANITIZER_HOOK extern "C" __attribute__((visibility("default"), used))

FOLDREMOVAL_SANITIZER_HOOK const char* __asan_default_options()
{
  return "halt_on_error=1:detect_leaks=1:detect_stack_use_after_return=1:strict_init_order=1";
}

FOLDREMOVAL_SANITIZER_HOOK const char* __ubsan_default_options()
{
  return "print_stacktrace=1:halt_on_error=1";
}

FOLDREMOVAL_SANITIZER_HOOK const char* __lsan_default_suppressions()
{
  return "";
}

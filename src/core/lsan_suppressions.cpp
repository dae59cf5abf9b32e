// LeakSanitizer's built-in suppressions for sanitizer builds (NHTRACK_SANITIZE=ON), compiled
// into every executable that links nhtrack. CLN, the number library under GiNaC, allocates
// 26 bytes in a static initializer that it never frees; LeakSanitizer reports it at exit of
// any program that loads libcln, before main() has run a line of ours. GiNaC's
// power::derivative leaks one 40-byte node when differentiation throws (the bad-input path of
// ExpressionLimits.GinacErrorsWhileDifferentiatingAreBadInput, inside libginac). Nothing else
// is suppressed.
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libcln.so\nleak:GiNaC::power::derivative\n";
}

// and no "Suppressions used" report at exit: the tests compare a program's stderr exactly
extern "C" const char* __lsan_default_options() { return "print_suppressions=0"; }

// LeakSanitizer suppressions for the render tests (used only in the ASan build; in other builds the
// function is never called). Mesa's gallium OSMesa frontend keeps one small buffer record per
// OSMesaMakeCurrent buffer (~480 bytes) in a global list that OSMesaDestroyContext never frees; it
// is Mesa's, bounded by the number of contexts, and not reachable from our code.
extern "C" const char* __lsan_default_suppressions();
extern "C" const char* __lsan_default_suppressions() { return "leak:libOSMesa.so\n"; }

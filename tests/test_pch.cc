// The program that owns the tests' precompiled headers (tests/CMakeLists.txt); it does nothing.
int main() { return 0; }

#include <cstdio>
int main() { std::puts("arbormesh 0.1.0"); return 0; }

// The allocation counter of the distance tests (a replaced global operator new), shared so the
// solver tests can check that an LM iteration does not allocate.
#include "../distance/alloc_counter.cpp"

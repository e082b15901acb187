// Process-wide memory policy of the shapesim program (not of the library).
#ifndef ProcessMemory_h
#define ProcessMemory_h

namespace shapesim
{
// Keeps freed memory in malloc's heap for reuse and asks the kernel for
// transparent huge pages on the heap's reserve (the effect of glibc's
// glibc.malloc.hugetlb=1 tunable). A no-op where glibc or Linux is absent.
void UseLargeHeapPages();
}

#endif

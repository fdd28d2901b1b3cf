// The program's memory allocator: jemalloc (Debian's libjemalloc), configured here at build time.
//
// Why: a padded HHD (5.6 M nodes, 33 M cells, 14 GB peak) allocates and frees tens of GB of large
// arrays (per-system matrices, AMG hierarchies, Krylov vectors). With glibc's malloc every large
// block is a fresh mmap, so each one is faulted in again 4 KiB at a time, and on a virtual machine
// a page fault is expensive: 73 s of the 265 s of CPU time were system time. jemalloc backs its
// extents with transparent huge pages (`thp:always`, i.e. madvise(MADV_HUGEPAGE); the kernel's
// default THP mode here is `madvise`), which cuts the faults by ~500× per byte and the TLB misses
// of the sparse kernels with them: the paper-padding command went from 174 s to 128 s, the
// 56 000-node one from 2.7 to 2.3 s (docs/performance.md, the jemalloc row of "Current code"). The default decay
// (freed pages go back to the OS after 10 s) is kept: never returning them was 5 % faster again
// but raised the peak RSS by 20 %, past the 16 GiB budget at the paper's padding.
//
// Numbers do not depend on the allocator (checked: nodes.csv and cells.csv byte for byte the
// same as with glibc's malloc). Sanitizer and fuzzing builds keep their own allocators (CMake
// option GH_JEMALLOC).
extern "C" {
// Read by jemalloc when it initialises, before main (jemalloc's documented `malloc_conf` symbol).
// NOLINTNEXTLINE: the name and linkage are fixed by jemalloc.
extern const char* const malloc_conf;
const char* const malloc_conf = "thp:always,metadata_thp:auto";
}

/* ProcessPrng, the one function of bcryptprimitives.dll that Rust's std imports, for wine 8.0,
 * which lacks that DLL: built beside the cross-compiled ABI suites by xtask/src/wine.rs. */
#include <windows.h>
#include <ntsecapi.h>

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T len) { return RtlGenRandom(data, (ULONG)len); }

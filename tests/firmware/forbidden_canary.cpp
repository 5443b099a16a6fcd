// Compiled, never linked: references every kind of symbol a firmware image must not contain, so
// that check_symbols.cmake can be shown to catch each one (firmware.symbol_check_catches_forbidden).
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <new>

extern "C" {
void* __cxa_allocate_exception(std::size_t);
void __cxa_throw(void*, void*, void (*)(void*));
void* __cxa_begin_catch(void*);
void __cxa_end_catch();
int __cxa_atexit(void (*)(void*), void*, void*);
int __gxx_personality_v0();
int _Unwind_Resume(void*);
void* _sbrk(int);
}

void* volatile g_sink;
void Sink(void* p) { g_sink = p; }

void ReferenceEverything() {
  Sink(std::malloc(4));
  Sink(std::calloc(1, 4));
  Sink(std::realloc(g_sink, 8));
  std::free(g_sink);
  Sink(::operator new(4));
  Sink(::operator new[](4));
  Sink(::operator new(4, std::nothrow));
  Sink(::operator new(4, std::align_val_t{32}));
  ::operator delete(g_sink);
  ::operator delete[](g_sink);
  ::operator delete(g_sink, std::size_t{4});
  ::operator delete(g_sink, std::align_val_t{32});
  Sink(__cxa_allocate_exception(4));
  __cxa_throw(g_sink, nullptr, nullptr);
  Sink(__cxa_begin_catch(g_sink));
  __cxa_end_catch();
  __cxa_atexit(nullptr, nullptr, nullptr);
  __gxx_personality_v0();
  _Unwind_Resume(g_sink);
  Sink(_sbrk(4));
  char text[8];
  std::printf("%d", 1);
  std::snprintf(text, sizeof text, "%d", 2);
  std::fprintf(stderr, "%d", 3);
}

// Runtime dispatch: which kernel paths this CPU can run, decided once.
#include <cstring>

#include "trajrt/kernels/kernel_table.h"

namespace trajrt::kernels {

const KernelTable& avx512_kernels();
const KernelTable& avx512_bf16_kernels();  // the same path plus the bf16 product
const KernelTable& avx2_kernels();

namespace {

struct Available {
  const KernelTable* tables[3];
  size_t count = 0;
  Available() {
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl") &&
        __builtin_cpu_supports("avx512bw"))
      tables[count++] = __builtin_cpu_supports("avx512bf16") ? &avx512_bf16_kernels() : &avx512_kernels();
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) tables[count++] = &avx2_kernels();
    tables[count++] = &scalar_kernels();
  }
};

const Available& available() {
  static const Available a;
  return a;
}

}  // namespace

const KernelTable* const* available_kernels(size_t* count) {
  *count = available().count;
  return available().tables;
}

const KernelTable* select_kernels(const char* name) {
  const Available& a = available();
  if (!name || !*name) return a.tables[0];
  for (size_t i = 0; i < a.count; ++i)
    if (std::strcmp(a.tables[i]->name, name) == 0) return a.tables[i];
  return nullptr;
}

}  // namespace trajrt::kernels

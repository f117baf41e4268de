// A restricted pickle reader: a small pickle machine for the opcodes and globals
// that Trajectron++'s processed environments (`dill` pickles written by
// experiments/*/process_data.py) use, and nothing else. It reads a data format;
// it never runs code:
//   * the only callables are a fixed table of stand-ins for the globals such a
//     file names (their classes become plain `object` values holding the state
//     BUILD gives them; numpy arrays and scalars are decoded from their bytes);
//     any other global is refused by name before anything is called;
//   * opcodes outside the table (PERSID, EXT*, INST, OBJ, NEWOBJ_EX, ...) are refused;
//   * every size is bounded by the input (memo, stack, strings, array bytes), an
//     array's byte count must equal its shape times its item size, and the total
//     input is capped (kMaxPickleBytes).
// Values live in an arena owned by the PickleDocument, so reference cycles a
// hostile pickle builds (a list appended to itself) cost no leak and no recursion.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "trajrt/status.h"

namespace trajrt::data::pickle {

constexpr size_t kMaxPickleBytes = size_t{1} << 30;  // 1 GiB

// The globals the reader knows (Trajectron++'s environment classes and the
// numpy/dill/collections helpers their pickles name).
enum class Global {
  environment,          // environment.environment.Environment
  scene,                // environment.scene.Scene
  node,                 // environment.node.Node
  node_type,            // environment.node_type.NodeType
  node_type_enum,       // environment.node_type.NodeTypeEnum (a list subclass)
  double_header_array,  // environment.data_structures.DoubleHeaderNumpyArray
  ordered_dict,         // collections.OrderedDict
  create_array,         // dill._dill._create_array
  numpy_reconstruct,    // numpy.core.multiarray._reconstruct
  numpy_ndarray,        // numpy.ndarray
  numpy_dtype,          // numpy.dtype
  numpy_scalar,         // numpy.core.multiarray.scalar
};
std::string global_name(Global g);  // "module.name"

// The numpy dtypes these files use; others are refused.
enum class DType { f8, i8, i2 };

struct Value;

struct NdArray {
  std::vector<size_t> shape;
  bool fortran_order = false;
  std::vector<double> data;  // in the stored order (row- or column-major)
};

enum class Kind { none, boolean, integer, floating, string, bytes, tuple, list, dict, global, object, dtype, array };

struct Value {
  Kind kind = Kind::none;
  bool boolean = false;
  int64_t integer = 0;
  double floating = 0;
  std::string text;                                // string, bytes
  std::vector<Value*> items;                       // tuple, list, a list subclass's items
  std::vector<std::pair<Value*, Value*>> entries;  // dict (insertion order)
  Global global{};                                 // global; object: its class
  Value* state = nullptr;                          // object: what BUILD gave it
  DType dtype{};                                   // dtype
  bool dtype_built = false;                        // dtype: BUILD checked its byte order
  NdArray array;                                   // array
  bool array_built = false;                        // array: __setstate__ filled it

  // dict and object-with-dict-state lookup by string key; nullptr when absent.
  const Value* get(const std::string& key) const;
};

const char* kind_name(Kind k);

class PickleDocument {
 public:
  const Value* root() const { return root_; }

 private:
  friend class Machine;
  std::vector<std::unique_ptr<Value>> arena_;
  Value* root_ = nullptr;
};

// Runs the restricted machine over `bytes`; `source` names the input in errors.
Result<PickleDocument> load_pickle(const uint8_t* bytes, size_t size, const std::string& source);

}  // namespace trajrt::data::pickle

#include "pickle_vm.h"

#include <cmath>
#include <cstring>
#include <limits>

namespace trajrt::data::pickle {
namespace {

// A pickle of N bytes makes at most N values; this caps the arena whatever the
// input size (a Value is ~150 bytes), far above the ~0.3 M values of univ_test.pkl.
constexpr size_t kMaxValues = size_t{1} << 22;

struct GlobalEntry {
  const char* module;
  const char* name;
  Global global;
};
constexpr GlobalEntry kGlobals[] = {
    {"environment.environment", "Environment", Global::environment},
    {"environment.scene", "Scene", Global::scene},
    {"environment.node", "Node", Global::node},
    {"environment.node_type", "NodeType", Global::node_type},
    {"environment.node_type", "NodeTypeEnum", Global::node_type_enum},
    {"environment.data_structures", "DoubleHeaderNumpyArray", Global::double_header_array},
    {"collections", "OrderedDict", Global::ordered_dict},
    {"dill._dill", "_create_array", Global::create_array},
    {"numpy.core.multiarray", "_reconstruct", Global::numpy_reconstruct},
    {"numpy", "ndarray", Global::numpy_ndarray},
    {"numpy", "dtype", Global::numpy_dtype},
    {"numpy.core.multiarray", "scalar", Global::numpy_scalar},
};

bool is_class(Global g) {
  switch (g) {
    case Global::environment:
    case Global::scene:
    case Global::node:
    case Global::node_type:
    case Global::node_type_enum:
    case Global::double_header_array:
      return true;
    default:
      return false;
  }
}

struct DTypeEntry {
  const char* name;
  DType dtype;
  size_t itemsize;
};
constexpr DTypeEntry kDTypes[] = {{"f8", DType::f8, 8}, {"i8", DType::i8, 8}, {"i2", DType::i2, 2}};

size_t itemsize(DType d) {
  for (const DTypeEntry& e : kDTypes)
    if (e.dtype == d) return e.itemsize;
  return 0;
}

uint64_t read_le(const uint8_t* p, size_t n) {
  uint64_t v = 0;
  for (size_t i = 0; i < n; ++i) v |= uint64_t{p[i]} << (8 * i);
  return v;
}

// One little-endian element of an integer dtype.
int64_t decode_integer(const uint8_t* p, DType d) {
  return d == DType::i8 ? static_cast<int64_t>(read_le(p, 8))
                        : static_cast<int16_t>(static_cast<uint16_t>(read_le(p, 2)));
}

// One little-endian element of `d` as a double.
double decode_element(const uint8_t* p, DType d) {
  if (d != DType::f8) return static_cast<double>(decode_integer(p, d));
  const uint64_t bits = read_le(p, 8);
  double x;
  std::memcpy(&x, &bits, sizeof x);
  return x;
}

}  // namespace

std::string global_name(Global g) {
  for (const GlobalEntry& e : kGlobals)
    if (e.global == g) return std::string(e.module) + "." + e.name;
  return "?";
}

const char* kind_name(Kind k) {
  static const char* const names[] = {"None", "bool", "int",    "float",  "str",   "bytes",  "tuple",
                                      "list", "dict", "global", "object", "dtype", "ndarray"};
  return names[static_cast<int>(k)];
}

const Value* Value::get(const std::string& key) const {
  const Value* dict = kind == Kind::object ? state : this;
  if (!dict || dict->kind != Kind::dict) return nullptr;
  // Later SETITEMs of a key override earlier ones, as in a Python dict.
  for (auto it = dict->entries.rbegin(); it != dict->entries.rend(); ++it)
    if (it->first->kind == Kind::string && it->first->text == key) return it->second;
  return nullptr;
}

// The machine: a stack with marks, a memo, and the arena its values live in.
class Machine {
 public:
  Machine(const uint8_t* bytes, size_t size, const std::string& source)
      : p_(bytes), end_(bytes + size), begin_(bytes), source_(source) {}

  Result<PickleDocument> run();

 private:
  Status step(uint8_t op, bool& stop);
  Status error(const std::string& what) const {
    return Status::InvalidArgument(source_ + ": pickle offset " + std::to_string(op_offset_) + ": " + what);
  }

  // Input.
  Status take(size_t n, const uint8_t*& out);
  Status take_uint(size_t n, uint64_t& out);
  Status take_text(size_t length_bytes, Kind kind);
  Status take_line(std::string& out);

  // Values and the stack.
  Result<Value*> make(Kind k);
  Status push_new(Kind k, Value*& out);
  Status pop(Value*& out);
  Status top(Value*& out);
  Status pop_mark(std::vector<Value*>& items);
  Status push_tuple(size_t n);

  // Opcodes with more to them.
  Status resolve_global(const std::string& module, const std::string& name);
  Status new_object();
  Status reduce();
  Status build();
  Status append_items(std::vector<Value*> items);
  Status set_items(std::vector<Value*> items);
  Status memo_put(uint64_t index);
  Status memo_get(uint64_t index);

  // numpy.
  Status make_dtype(const std::vector<Value*>& args, Value*& out);
  Status build_dtype(Value& dtype, const Value& state);
  Status make_scalar(const std::vector<Value*>& args, Value*& out);
  Status check_reconstruct_args(const Value& args);
  Status set_array_state(Value& array, const Value& state);

  const uint8_t* p_;
  const uint8_t* end_;
  const uint8_t* begin_;
  size_t op_offset_ = 0;
  std::string source_;
  PickleDocument doc_;
  std::vector<Value*> stack_, memo_;
  std::vector<size_t> marks_;
};

Status Machine::take(size_t n, const uint8_t*& out) {
  if (static_cast<size_t>(end_ - p_) < n) return error("truncated (needs " + std::to_string(n) + " more bytes)");
  out = p_;
  p_ += n;
  return Status::Ok();
}

Status Machine::take_uint(size_t n, uint64_t& out) {
  const uint8_t* b;
  TRAJRT_RETURN_IF_ERROR(take(n, b));
  out = read_le(b, n);
  return Status::Ok();
}

Status Machine::take_text(size_t length_bytes, Kind kind) {
  uint64_t n;
  TRAJRT_RETURN_IF_ERROR(take_uint(length_bytes, n));
  const uint8_t* b;
  TRAJRT_RETURN_IF_ERROR(take(static_cast<size_t>(n), b));
  Value* v = nullptr;
  TRAJRT_RETURN_IF_ERROR(push_new(kind, v));
  v->text.assign(reinterpret_cast<const char*>(b), static_cast<size_t>(n));
  return Status::Ok();
}

Status Machine::take_line(std::string& out) {
  const void* nl = std::memchr(p_, '\n', static_cast<size_t>(end_ - p_));
  if (!nl) return error("truncated (a GLOBAL line has no newline)");
  const uint8_t* e = static_cast<const uint8_t*>(nl);
  out.assign(reinterpret_cast<const char*>(p_), static_cast<size_t>(e - p_));
  p_ = e + 1;
  return Status::Ok();
}

Result<Value*> Machine::make(Kind k) {
  if (doc_.arena_.size() >= kMaxValues) return error("more than " + std::to_string(kMaxValues) + " values");
  doc_.arena_.push_back(std::make_unique<Value>());
  doc_.arena_.back()->kind = k;
  return doc_.arena_.back().get();
}

Status Machine::push_new(Kind k, Value*& out) {
  auto v = make(k);
  if (!v.ok()) return v.status();
  out = *v;
  stack_.push_back(out);
  return Status::Ok();
}

Status Machine::pop(Value*& out) {
  if (stack_.size() <= (marks_.empty() ? 0 : marks_.back())) return error("stack underflow");
  out = stack_.back();
  stack_.pop_back();
  return Status::Ok();
}

Status Machine::top(Value*& out) {
  if (stack_.size() <= (marks_.empty() ? 0 : marks_.back())) return error("stack underflow");
  out = stack_.back();
  return Status::Ok();
}

Status Machine::pop_mark(std::vector<Value*>& items) {
  if (marks_.empty()) return error("no MARK to pop to");
  const size_t at = marks_.back();
  marks_.pop_back();
  items.assign(stack_.begin() + static_cast<long>(at), stack_.end());
  stack_.resize(at);
  return Status::Ok();
}

Status Machine::push_tuple(size_t n) {
  std::vector<Value*> items(n);
  for (size_t i = n; i-- > 0;) TRAJRT_RETURN_IF_ERROR(pop(items[i]));
  Value* t = nullptr;
  TRAJRT_RETURN_IF_ERROR(push_new(Kind::tuple, t));
  t->items = std::move(items);
  return Status::Ok();
}

Status Machine::resolve_global(const std::string& module, const std::string& name) {
  for (const GlobalEntry& e : kGlobals) {
    if (module == e.module && name == e.name) {
      Value* v = nullptr;
      TRAJRT_RETURN_IF_ERROR(push_new(Kind::global, v));
      v->global = e.global;
      return Status::Ok();
    }
  }
  return error("pickle names global '" + module + "." + name + "', which a Trajectron++ environment does not contain");
}

Status Machine::new_object() {
  Value *args = nullptr, *cls = nullptr;
  TRAJRT_RETURN_IF_ERROR(pop(args));
  TRAJRT_RETURN_IF_ERROR(pop(cls));
  if (cls->kind != Kind::global || !is_class(cls->global))
    return error("NEWOBJ of a " + (cls->kind == Kind::global ? global_name(cls->global) : kind_name(cls->kind)) +
                 ", not of a Trajectron++ environment class");
  if (args->kind != Kind::tuple || !args->items.empty())
    return error("NEWOBJ of " + global_name(cls->global) + " with arguments");
  Value* obj = nullptr;
  TRAJRT_RETURN_IF_ERROR(push_new(Kind::object, obj));
  obj->global = cls->global;
  return Status::Ok();
}

Status Machine::make_dtype(const std::vector<Value*>& args, Value*& out) {
  if (args.size() != 3 || args[0]->kind != Kind::string) return error("numpy.dtype needs (name, align, copy)");
  for (const DTypeEntry& e : kDTypes) {
    if (args[0]->text == e.name) {
      TRAJRT_RETURN_IF_ERROR(push_new(Kind::dtype, out));
      out->dtype = e.dtype;
      return Status::Ok();
    }
  }
  return error("numpy dtype '" + args[0]->text + "' is not supported (f8, i8, i2)");
}

Status Machine::build_dtype(Value& dtype, const Value& state) {
  // numpy's dtype state: (version, byte order, subarray, names, fields, elsize, alignment, flags).
  if (state.kind != Kind::tuple || state.items.size() < 2 || state.items[1]->kind != Kind::string)
    return error("numpy dtype state is not (version, byte order, ...)");
  if (state.items[1]->text != "<")
    return error("numpy dtype byte order '" + state.items[1]->text + "' is not supported (little-endian '<' only)");
  for (size_t i = 2; i < state.items.size() && i < 5; ++i)
    if (state.items[i]->kind != Kind::none) return error("structured or sub-array numpy dtypes are not supported");
  dtype.dtype_built = true;
  return Status::Ok();
}

Status Machine::make_scalar(const std::vector<Value*>& args, Value*& out) {
  if (args.size() != 2 || args[0]->kind != Kind::dtype || args[1]->kind != Kind::bytes)
    return error("numpy scalar needs (dtype, bytes)");
  const Value& dt = *args[0];
  if (!dt.dtype_built) return error("numpy scalar of a dtype without its byte order");
  if (args[1]->text.size() != itemsize(dt.dtype)) return error("numpy scalar with the wrong byte count");
  const uint8_t* b = reinterpret_cast<const uint8_t*>(args[1]->text.data());
  if (dt.dtype == DType::f8) {
    TRAJRT_RETURN_IF_ERROR(push_new(Kind::floating, out));
    out->floating = decode_element(b, dt.dtype);
  } else {
    TRAJRT_RETURN_IF_ERROR(push_new(Kind::integer, out));
    out->integer = decode_integer(b, dt.dtype);
  }
  return Status::Ok();
}

// _reconstruct(numpy.ndarray, (0,), b'b'): how numpy pickles start an array.
Status Machine::check_reconstruct_args(const Value& args) {
  const bool ok = args.kind == Kind::tuple && args.items.size() == 3 && args.items[0]->kind == Kind::global &&
                  args.items[0]->global == Global::numpy_ndarray && args.items[1]->kind == Kind::tuple &&
                  args.items[2]->kind == Kind::bytes;
  return ok ? Status::Ok() : error("numpy _reconstruct needs (numpy.ndarray, shape, dtype code)");
}

// ndarray.__setstate__((version, shape, dtype, is_fortran, raw bytes)).
Status Machine::set_array_state(Value& array, const Value& state) {
  if (array.array_built) return error("numpy array state set twice");
  if (state.kind != Kind::tuple || state.items.size() != 5)
    return error("numpy array state is not (version, shape, dtype, is_fortran, data)");
  const Value &shape = *state.items[1], &dtype = *state.items[2], &fortran = *state.items[3], &raw = *state.items[4];
  if (shape.kind != Kind::tuple || shape.items.size() > 8) return error("numpy array shape is not a tuple of <= 8");
  if (dtype.kind != Kind::dtype || !dtype.dtype_built) return error("numpy array without a supported dtype");
  if (fortran.kind != Kind::boolean) return error("numpy array order flag is not a bool");
  if (raw.kind != Kind::bytes) return error("numpy array data is not bytes (object arrays are not supported)");
  const size_t size = itemsize(dtype.dtype);
  size_t count = 1;
  NdArray& a = array.array;
  for (const Value* d : shape.items) {
    if (d->kind != Kind::integer || d->integer < 0) return error("numpy array dimension is not a count");
    const auto n = static_cast<uint64_t>(d->integer);
    if (n > raw.text.size() || (n && count > raw.text.size() / n)) return error("numpy array shape exceeds its data");
    count *= static_cast<size_t>(n);
    a.shape.push_back(static_cast<size_t>(n));
  }
  if (count * size != raw.text.size())
    return error("numpy array of " + std::to_string(count) + " elements holds " + std::to_string(raw.text.size()) +
                 " bytes");
  a.fortran_order = fortran.boolean;
  a.data.resize(count);
  const uint8_t* b = reinterpret_cast<const uint8_t*>(raw.text.data());
  for (size_t i = 0; i < count; ++i) a.data[i] = decode_element(b + i * size, dtype.dtype);
  array.array_built = true;
  return Status::Ok();
}

Status Machine::reduce() {
  Value *args = nullptr, *fn = nullptr;
  TRAJRT_RETURN_IF_ERROR(pop(args));
  TRAJRT_RETURN_IF_ERROR(pop(fn));
  if (fn->kind != Kind::global) return error(std::string("REDUCE calls a ") + kind_name(fn->kind));
  if (args->kind != Kind::tuple) return error("REDUCE arguments are not a tuple");
  const std::vector<Value*>& a = args->items;
  Value* out = nullptr;
  switch (fn->global) {
    case Global::ordered_dict:
      if (!a.empty()) return error("collections.OrderedDict with arguments");
      return push_new(Kind::dict, out);
    case Global::numpy_dtype:
      return make_dtype(a, out);
    case Global::numpy_scalar:
      return make_scalar(a, out);
    case Global::numpy_reconstruct:
      TRAJRT_RETURN_IF_ERROR(check_reconstruct_args(*args));
      return push_new(Kind::array, out);
    case Global::create_array: {
      // dill's _create_array(f, args, state, npdict): f(*args).__setstate__(state).
      if (a.size() < 3 || a.size() > 4 || a[0]->kind != Kind::global || a[0]->global != Global::numpy_reconstruct)
        return error("dill _create_array needs (numpy _reconstruct, args, state[, npdict])");
      if (a.size() == 4 && a[3]->kind != Kind::none) return error("dill _create_array with an array __dict__");
      TRAJRT_RETURN_IF_ERROR(check_reconstruct_args(*a[1]));
      TRAJRT_RETURN_IF_ERROR(push_new(Kind::array, out));
      return set_array_state(*out, *a[2]);
    }
    default:
      return error("global '" + global_name(fn->global) + "' cannot be called");
  }
}

Status Machine::build() {
  Value *state = nullptr, *target = nullptr;
  TRAJRT_RETURN_IF_ERROR(pop(state));
  TRAJRT_RETURN_IF_ERROR(top(target));
  switch (target->kind) {
    case Kind::dtype:
      return build_dtype(*target, *state);
    case Kind::array:
      return set_array_state(*target, *state);
    case Kind::object:
      if (state->kind != Kind::dict)
        return error("BUILD of a " + global_name(target->global) + " with a " + kind_name(state->kind) + " state");
      // Each object is built once: a second BUILD (object.__dict__.update) could
      // otherwise copy a large dict again and again for 3 bytes of input.
      if (target->state) return error("BUILD of a " + global_name(target->global) + " twice");
      target->state = state;
      return Status::Ok();
    default:
      return error(std::string("BUILD of a ") + kind_name(target->kind));
  }
}

Status Machine::append_items(std::vector<Value*> items) {
  Value* target = nullptr;
  TRAJRT_RETURN_IF_ERROR(top(target));
  const bool list_like =
      target->kind == Kind::list || (target->kind == Kind::object && target->global == Global::node_type_enum);
  if (!list_like) return error(std::string("APPEND to a ") + kind_name(target->kind));
  target->items.insert(target->items.end(), items.begin(), items.end());
  return Status::Ok();
}

Status Machine::set_items(std::vector<Value*> items) {
  Value* target = nullptr;
  TRAJRT_RETURN_IF_ERROR(top(target));
  if (target->kind != Kind::dict) return error(std::string("SETITEM on a ") + kind_name(target->kind));
  if (items.size() % 2) return error("SETITEMS with an odd number of items");
  for (size_t i = 0; i < items.size(); i += 2) target->entries.emplace_back(items[i], items[i + 1]);
  return Status::Ok();
}

Status Machine::memo_put(uint64_t index) {
  Value* v = nullptr;
  TRAJRT_RETURN_IF_ERROR(top(v));
  if (index < memo_.size())
    memo_[static_cast<size_t>(index)] = v;
  else if (index == memo_.size())
    memo_.push_back(v);
  else
    return error("memo index " + std::to_string(index) + " skips entries");
  return Status::Ok();
}

Status Machine::memo_get(uint64_t index) {
  if (index >= memo_.size()) return error("memo index " + std::to_string(index) + " was never stored");
  stack_.push_back(memo_[static_cast<size_t>(index)]);
  return Status::Ok();
}

Status Machine::step(uint8_t op, bool& stop) {
  Value* v = nullptr;
  uint64_t n;
  std::vector<Value*> items;
  switch (op) {
    case 0x80:  // PROTO
      TRAJRT_RETURN_IF_ERROR(take_uint(1, n));
      if (n > 5) return error("pickle protocol " + std::to_string(n) + " is not supported (<= 5)");
      return Status::Ok();
    case 0x95:  // FRAME: a length hint only
      return take_uint(8, n);
    case '.':  // STOP
      stop = true;
      return Status::Ok();
    case '(':  // MARK
      marks_.push_back(stack_.size());
      return Status::Ok();
    case 'N':
      return push_new(Kind::none, v);
    case 0x88:  // NEWTRUE
    case 0x89:  // NEWFALSE
      TRAJRT_RETURN_IF_ERROR(push_new(Kind::boolean, v));
      v->boolean = op == 0x88;
      return Status::Ok();
    case 'J':  // BININT
    case 'K':  // BININT1
    case 'M':  // BININT2
      TRAJRT_RETURN_IF_ERROR(take_uint(op == 'J' ? 4 : op == 'K' ? 1 : 2, n));
      TRAJRT_RETURN_IF_ERROR(push_new(Kind::integer, v));
      v->integer = op == 'J' ? static_cast<int32_t>(static_cast<uint32_t>(n)) : static_cast<int64_t>(n);
      return Status::Ok();
    case 'G': {  // BINFLOAT: big-endian
      const uint8_t* b;
      TRAJRT_RETURN_IF_ERROR(take(8, b));
      uint64_t bits = 0;
      for (int i = 0; i < 8; ++i) bits = bits << 8 | b[i];
      TRAJRT_RETURN_IF_ERROR(push_new(Kind::floating, v));
      std::memcpy(&v->floating, &bits, sizeof bits);
      return Status::Ok();
    }
    case 0x8c:
      return take_text(1, Kind::string);  // SHORT_BINUNICODE
    case 'X':
      return take_text(4, Kind::string);  // BINUNICODE
    case 'C':
      return take_text(1, Kind::bytes);  // SHORT_BINBYTES
    case 'B':
      return take_text(4, Kind::bytes);  // BINBYTES
    case ')':
      return push_tuple(0);
    case 0x85:
      return push_tuple(1);
    case 0x86:
      return push_tuple(2);
    case 0x87:
      return push_tuple(3);
    case 't':  // TUPLE
      TRAJRT_RETURN_IF_ERROR(pop_mark(items));
      TRAJRT_RETURN_IF_ERROR(push_new(Kind::tuple, v));
      v->items = std::move(items);
      return Status::Ok();
    case ']':
      return push_new(Kind::list, v);
    case '}':
      return push_new(Kind::dict, v);
    case 'a':  // APPEND
      items.resize(1);
      TRAJRT_RETURN_IF_ERROR(pop(items[0]));
      return append_items(std::move(items));
    case 'e':  // APPENDS
      TRAJRT_RETURN_IF_ERROR(pop_mark(items));
      return append_items(std::move(items));
    case 's':  // SETITEM
      items.resize(2);
      TRAJRT_RETURN_IF_ERROR(pop(items[1]));
      TRAJRT_RETURN_IF_ERROR(pop(items[0]));
      return set_items(std::move(items));
    case 'u':  // SETITEMS
      TRAJRT_RETURN_IF_ERROR(pop_mark(items));
      return set_items(std::move(items));
    case 0x94:
      return memo_put(memo_.size());  // MEMOIZE
    case 'q':                         // BINPUT
    case 'r':                         // LONG_BINPUT
      TRAJRT_RETURN_IF_ERROR(take_uint(op == 'q' ? 1 : 4, n));
      return memo_put(n);
    case 'h':  // BINGET
    case 'j':  // LONG_BINGET
      TRAJRT_RETURN_IF_ERROR(take_uint(op == 'h' ? 1 : 4, n));
      return memo_get(n);
    case 0x93: {  // STACK_GLOBAL
      Value *name = nullptr, *module = nullptr;
      TRAJRT_RETURN_IF_ERROR(pop(name));
      TRAJRT_RETURN_IF_ERROR(pop(module));
      if (name->kind != Kind::string || module->kind != Kind::string) return error("STACK_GLOBAL of non-strings");
      return resolve_global(module->text, name->text);
    }
    case 'c': {  // GLOBAL (protocols 0-3)
      std::string module, name;
      TRAJRT_RETURN_IF_ERROR(take_line(module));
      TRAJRT_RETURN_IF_ERROR(take_line(name));
      return resolve_global(module, name);
    }
    case 0x81:
      return new_object();  // NEWOBJ
    case 'R':
      return reduce();
    case 'b':
      return build();
    default: {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02x", op);
      return error(std::string("opcode ") + hex + " is not one a Trajectron++ environment pickle uses");
    }
  }
}

Result<PickleDocument> Machine::run() {
  if (static_cast<size_t>(end_ - p_) > kMaxPickleBytes)
    return Status::InvalidArgument(source_ + ": larger than " + std::to_string(kMaxPickleBytes) + " bytes");
  bool stop = false;
  while (!stop) {
    op_offset_ = static_cast<size_t>(p_ - begin_);
    if (p_ == end_) return error("truncated (no STOP)");
    TRAJRT_RETURN_IF_ERROR(step(*p_++, stop));
  }
  if (stack_.empty()) return error("STOP with an empty stack");
  doc_.root_ = stack_.back();
  return std::move(doc_);
}

Result<PickleDocument> load_pickle(const uint8_t* bytes, size_t size, const std::string& source) {
  return Machine(bytes, size, source).run();
}

}  // namespace trajrt::data::pickle

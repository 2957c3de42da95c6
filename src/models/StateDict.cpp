#include "winnav/models/StateDict.h"

#include <caffe2/serialize/inline_container.h>

#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "winnav/core/AtomicFile.h"
#include "winnav/core/Error.h"
#include "winnav/models/TextEncoder.h"

namespace winnav::models {
namespace {

// ---- reading data.pkl ----------------------------------------------------------------------
// A pickle is a program for a small stack machine; torch.save's (protocol 2, or 4 when asked)
// uses the opcodes below. Values live in shared nodes so that the memo and the stack see the
// same dict while SETITEMS fills it.

struct Value;
using ValuePtr = std::shared_ptr<Value>;

struct Value {
  enum class Kind { kNone, kBool, kInt, kFloat, kString, kTuple, kList, kDict, kGlobal, kStorage, kTensor, kMark };
  Kind kind = Kind::kNone;
  int64_t i = 0;
  double f = 0;
  std::string s;  ///< string; "module.name" of a global; key of a storage
  std::vector<ValuePtr> items;                        ///< tuple, list
  std::vector<std::pair<ValuePtr, ValuePtr>> entries;  ///< dict, in insertion order
  torch::Tensor tensor;                               ///< tensor; a storage's bytes as a 1-D tensor
};

ValuePtr make(Value::Kind kind) {
  auto v = std::make_shared<Value>();
  v->kind = kind;
  return v;
}

/// Storage classes of torch.save's persistent ids ("torch FloatStorage") and their dtypes.
const std::map<std::string, torch::ScalarType>& storageTypes() {
  static const std::map<std::string, torch::ScalarType> types = {
      {"torch.FloatStorage", torch::kFloat},     {"torch.DoubleStorage", torch::kDouble},
      {"torch.HalfStorage", torch::kHalf},       {"torch.BFloat16Storage", torch::kBFloat16},
      {"torch.LongStorage", torch::kLong},       {"torch.IntStorage", torch::kInt},
      {"torch.ShortStorage", torch::kShort},     {"torch.CharStorage", torch::kChar},
      {"torch.ByteStorage", torch::kByte},       {"torch.BoolStorage", torch::kBool},
  };
  return types;
}

class Unpickler {
 public:
  Unpickler(const std::string& file, caffe2::serialize::PyTorchStreamReader& reader, const char* data, size_t size)
      : file_(file), reader_(reader), p_(data), end_(data + size), begin_(data) {}

  ValuePtr run() {
    while (true) {
      const size_t at = offset();
      const auto op = static_cast<uint8_t>(byte());
      switch (op) {
        case 0x80: byte(); break;            // PROTO n
        case 0x95: take(8); break;           // FRAME length: the frame is read as it comes
        case '.': return pop(at);            // STOP
        case '(': push(make(Value::Kind::kMark)); break;
        case '}': push(make(Value::Kind::kDict)); break;
        case ']': push(make(Value::Kind::kList)); break;
        case ')': push(make(Value::Kind::kTuple)); break;
        case 't': push(tupleOf(popMark(at))); break;
        case 0x85: case 0x86: case 0x87: {  // TUPLE1..3
          std::vector<ValuePtr> items(static_cast<size_t>(op - 0x84));
          for (size_t k = items.size(); k-- > 0;) items[k] = pop(at);
          push(tupleOf(std::move(items)));
          break;
        }
        case 'q': memo_[static_cast<uint8_t>(byte())] = top(at); break;   // BINPUT
        case 'r': memo_[static_cast<uint32_t>(uint(4))] = top(at); break;  // LONG_BINPUT
        case 0x94: memo_[static_cast<uint32_t>(memo_.size())] = top(at); break;  // MEMOIZE
        case 'h': push(memo(static_cast<uint8_t>(byte()), at)); break;           // BINGET
        case 'j': push(memo(static_cast<uint32_t>(uint(4)), at)); break;         // LONG_BINGET
        case 'c': {  // GLOBAL "module\nname\n"
          const std::string module = line(), name = line();
          push(global(module + "." + name));
          break;
        }
        case 0x93: {  // STACK_GLOBAL
          const ValuePtr name = pop(at), module = pop(at);
          push(global(module->s + "." + name->s));
          break;
        }
        case 'X': push(string(take(uint(4)))); break;   // BINUNICODE
        case 0x8c: push(string(take(static_cast<uint8_t>(byte())))); break;  // SHORT_BINUNICODE
        case 0x8d: push(string(take(uint(8)))); break;  // BINUNICODE8
        case 'J': push(integer(static_cast<int32_t>(uint(4)))); break;  // BININT
        case 'K': push(integer(static_cast<uint8_t>(byte()))); break;   // BININT1
        case 'M': push(integer(static_cast<int64_t>(uint(2)))); break;  // BININT2
        case 0x8a: {  // LONG1: n little-endian two's-complement bytes
          const size_t n = static_cast<uint8_t>(byte());
          check(n <= 8, at, "an integer wider than 64 bits");
          const std::string bytes = take(n);
          uint64_t u = 0;
          for (size_t k = 0; k < n; ++k) u |= static_cast<uint64_t>(static_cast<uint8_t>(bytes[k])) << (8 * k);
          if (n > 0 && n < 8 && (static_cast<uint8_t>(bytes[n - 1]) & 0x80)) u |= ~uint64_t{0} << (8 * n);
          push(integer(static_cast<int64_t>(u)));
          break;
        }
        case 'G': {  // BINFLOAT: big-endian double
          const std::string bytes = take(8);
          uint64_t u = 0;
          for (char b : bytes) u = (u << 8) | static_cast<uint8_t>(b);
          auto v = make(Value::Kind::kFloat);
          std::memcpy(&v->f, &u, sizeof u);
          push(v);
          break;
        }
        case 0x88: case 0x89: {  // NEWTRUE, NEWFALSE
          auto v = make(Value::Kind::kBool);
          v->i = op == 0x88;
          push(v);
          break;
        }
        case 'N': push(make(Value::Kind::kNone)); break;
        case 's': {  // SETITEM
          const ValuePtr value = pop(at), key = pop(at);
          dictAt(at)->entries.emplace_back(key, value);
          break;
        }
        case 'u': {  // SETITEMS
          std::vector<ValuePtr> kv = popMark(at);
          check(kv.size() % 2 == 0, at, "SETITEMS with an odd number of values");
          const ValuePtr d = dictAt(at);
          for (size_t k = 0; k < kv.size(); k += 2) d->entries.emplace_back(kv[k], kv[k + 1]);
          break;
        }
        case 'a': {  // APPEND
          const ValuePtr v = pop(at);
          listAt(at)->items.push_back(v);
          break;
        }
        case 'e': {  // APPENDS
          std::vector<ValuePtr> vs = popMark(at);
          const ValuePtr l = listAt(at);
          l->items.insert(l->items.end(), vs.begin(), vs.end());
          break;
        }
        case 'Q': push(storage(pop(at), at)); break;  // BINPERSID
        case 'R': {  // REDUCE
          const ValuePtr args = pop(at), callable = pop(at);
          push(reduce(callable, args, at));
          break;
        }
        case 'b': {  // BUILD: an OrderedDict's _metadata, a parameter's Python attributes: ignored
          pop(at);
          const ValuePtr target = top(at);
          check(target->kind == Value::Kind::kDict || target->kind == Value::Kind::kTensor, at,
                "state set on an object that is not a dict or a tensor");
          break;
        }
        default: fail(file_, ": data.pkl: pickle opcode 0x", hex(op), " at byte ", at,
                      " is not one a state dict uses (is this a torch.save file of tensors?)");
      }
    }
  }

 private:
  static std::string hex(uint8_t op) {
    static const char* digits = "0123456789abcdef";
    return {digits[op >> 4], digits[op & 15]};
  }
  size_t offset() const { return static_cast<size_t>(p_ - begin_); }
  void check(bool ok, size_t at, const std::string& what) const {
    WINNAV_CHECK(ok, file_, ": data.pkl: ", what, " at byte ", at);
  }
  char byte() {
    check(p_ < end_, offset(), "the pickle ends early");
    return *p_++;
  }
  std::string take(uint64_t n) {
    check(n <= static_cast<uint64_t>(end_ - p_), offset(), "the pickle ends early");
    std::string s(p_, static_cast<size_t>(n));
    p_ += n;
    return s;
  }
  uint64_t uint(int bytes) {
    const std::string b = take(static_cast<uint64_t>(bytes));
    uint64_t u = 0;
    for (int k = bytes; k-- > 0;) u = (u << 8) | static_cast<uint8_t>(b[static_cast<size_t>(k)]);
    return u;
  }
  std::string line() {
    std::string s;
    for (char c = byte(); c != '\n'; c = byte()) s += c;
    return s;
  }
  void push(ValuePtr v) { stack_.push_back(std::move(v)); }
  ValuePtr pop(size_t at) {
    check(!stack_.empty() && stack_.back()->kind != Value::Kind::kMark, at, "a value missing from the stack");
    ValuePtr v = std::move(stack_.back());
    stack_.pop_back();
    return v;
  }
  ValuePtr top(size_t at) const {
    check(!stack_.empty(), at, "an empty stack");
    return stack_.back();
  }
  std::vector<ValuePtr> popMark(size_t at) {
    size_t m = stack_.size();
    while (m > 0 && stack_[m - 1]->kind != Value::Kind::kMark) --m;
    check(m > 0, at, "no MARK before a sequence");
    std::vector<ValuePtr> items(stack_.begin() + static_cast<std::ptrdiff_t>(m), stack_.end());
    stack_.resize(m - 1);
    return items;
  }
  ValuePtr memo(uint32_t key, size_t at) const {
    const auto it = memo_.find(key);
    check(it != memo_.end(), at, "a memo entry read before it is written");
    return it->second;
  }
  ValuePtr dictAt(size_t at) const {
    const ValuePtr d = top(at);
    check(d->kind == Value::Kind::kDict, at, "items set on a value that is not a dict");
    return d;
  }
  ValuePtr listAt(size_t at) const {
    const ValuePtr l = top(at);
    check(l->kind == Value::Kind::kList, at, "items appended to a value that is not a list");
    return l;
  }
  static ValuePtr tupleOf(std::vector<ValuePtr> items) {
    auto v = make(Value::Kind::kTuple);
    v->items = std::move(items);
    return v;
  }
  static ValuePtr string(std::string s) {
    auto v = make(Value::Kind::kString);
    v->s = std::move(s);
    return v;
  }
  static ValuePtr integer(int64_t i) {
    auto v = make(Value::Kind::kInt);
    v->i = i;
    return v;
  }
  ValuePtr global(const std::string& name) {
    // torch::pickle_save (C++) tags its dict with its type: restore_type_tag(dict, "Dict[str, Tensor]").
    static const std::set<std::string> allowed = {"collections.OrderedDict", "torch._utils._rebuild_tensor_v2",
                                                  "torch._utils._rebuild_parameter",
                                                  "torch.jit._pickle.restore_type_tag"};
    WINNAV_CHECK(allowed.count(name) > 0 || storageTypes().count(name) > 0, file_, ": data.pkl refers to ", name,
                 ", which a state dict of tensors does not hold; winnav does not run pickled Python objects");
    auto v = make(Value::Kind::kGlobal);
    v->s = name;
    return v;
  }
  std::vector<int64_t> ints(const ValuePtr& tuple, size_t at) const {
    check(tuple->kind == Value::Kind::kTuple, at, "a size or stride that is not a tuple");
    std::vector<int64_t> out;
    for (const auto& v : tuple->items) {
      check(v->kind == Value::Kind::kInt, at, "a size or stride that is not an integer");
      out.push_back(v->i);
    }
    return out;
  }

  /// ('storage', torch.FloatStorage, key, location, numel) -> the storage's bytes, read once
  /// per key (tensors that are views of one storage share it).
  ValuePtr storage(const ValuePtr& pid, size_t at) {
    check(pid->kind == Value::Kind::kTuple && pid->items.size() == 5 && pid->items[0]->s == "storage" &&
              pid->items[1]->kind == Value::Kind::kGlobal && pid->items[2]->kind == Value::Kind::kString &&
              pid->items[4]->kind == Value::Kind::kInt,
          at, "a persistent id that is not a torch storage");
    const auto type = storageTypes().find(pid->items[1]->s);
    check(type != storageTypes().end(), at, "a storage of type " + pid->items[1]->s);
    const std::string key = pid->items[2]->s;
    auto& cached = storages_[key];
    if (!cached) {
      const std::string record = "data/" + key;
      WINNAV_CHECK(reader_.hasRecord(record), file_, ": the archive has no record '", record, "' for a storage");
      auto [ptr, bytes] = reader_.getRecord(record);
      const int64_t numel = pid->items[4]->i;
      const auto elementSize = static_cast<int64_t>(c10::elementSize(type->second));
      WINNAV_CHECK(numel >= 0 && static_cast<int64_t>(bytes) >= numel * elementSize, file_, ": storage '", key,
                   "' holds ", bytes, " bytes, fewer than its ", numel, " elements need");
      torch::Tensor t = torch::empty({numel}, torch::TensorOptions().dtype(type->second));
      std::memcpy(t.data_ptr(), ptr.get(), static_cast<size_t>(numel * elementSize));
      cached = make(Value::Kind::kStorage);
      cached->tensor = t;
      cached->s = key;
    }
    return cached;
  }

  ValuePtr reduce(const ValuePtr& callable, const ValuePtr& args, size_t at) {
    check(callable->kind == Value::Kind::kGlobal && args->kind == Value::Kind::kTuple, at,
          "a call of something that is not a known function");
    const std::string& name = callable->s;
    if (name == "collections.OrderedDict") return make(Value::Kind::kDict);
    if (name == "torch.jit._pickle.restore_type_tag") {
      check(!args->items.empty(), at, "a type tag without its value");
      return args->items[0];
    }
    if (name == "torch._utils._rebuild_parameter") {
      check(!args->items.empty() && args->items[0]->kind == Value::Kind::kTensor, at, "a parameter without a tensor");
      return args->items[0];
    }
    if (name == "torch._utils._rebuild_tensor_v2") {
      // (storage, offset, size, stride, requires_grad, backward_hooks[, metadata])
      check(args->items.size() >= 4 && args->items[0]->kind == Value::Kind::kStorage &&
                args->items[1]->kind == Value::Kind::kInt,
            at, "a tensor without its storage, offset, size and stride");
      const torch::Tensor& flat = args->items[0]->tensor;
      const int64_t storageOffset = args->items[1]->i;
      const std::vector<int64_t> size = ints(args->items[2], at), stride = ints(args->items[3], at);
      check(size.size() == stride.size(), at, "a tensor whose size and stride differ in length");
      int64_t last = storageOffset;  // the furthest element the view reads
      for (size_t d = 0; d < size.size(); ++d) {
        check(size[d] >= 0 && stride[d] >= 0, at, "a negative size or stride");
        if (size[d] == 0) last = -1;
        if (last >= 0) last += (size[d] - 1) * stride[d];
      }
      check(storageOffset >= 0 && last < flat.numel(), at, "a tensor that reaches past its storage");
      auto v = make(Value::Kind::kTensor);
      v->tensor = flat.as_strided(size, stride, storageOffset).clone();
      return v;
    }
    fail(file_, ": data.pkl calls ", name, " at byte ", at, ", which a state dict does not");
  }

  std::string file_;
  caffe2::serialize::PyTorchStreamReader& reader_;
  const char* p_;
  const char* end_;
  const char* begin_;
  std::vector<ValuePtr> stack_;
  std::map<uint32_t, ValuePtr> memo_;
  std::map<std::string, ValuePtr> storages_;
};

void flatten(const ValuePtr& v, const std::string& prefix, NamedTensors& out, std::set<std::string>& seen,
             const std::string& file) {
  if (v->kind == Value::Kind::kTensor) {
    WINNAV_CHECK(seen.insert(prefix).second, file, ": the name '", prefix, "' appears twice");
    out.emplace_back(prefix, v->tensor);
    return;
  }
  if (v->kind != Value::Kind::kDict) return;  // numbers, strings, lists beside the tensors
  for (const auto& [key, value] : v->entries) {
    std::string name;
    if (key->kind == Value::Kind::kString) {
      name = key->s;
    } else if (key->kind == Value::Kind::kInt) {
      name = std::to_string(key->i);
    } else {
      continue;
    }
    flatten(value, prefix.empty() ? name : prefix + "." + name, out, seen, file);
  }
}

std::unique_ptr<caffe2::serialize::PyTorchStreamReader> openZip(const std::filesystem::path& file) {
  try {
    return std::make_unique<caffe2::serialize::PyTorchStreamReader>(file.string());
  } catch (const c10::Error&) {
    return nullptr;
  }
}

std::string archiveBytes(torch::serialize::OutputArchive& archive) {
  std::ostringstream bytes;
  archive.save_to(bytes);
  return bytes.str();
}

void readArchive(torch::serialize::InputArchive& archive, const std::string& prefix, NamedTensors& out) {
  for (const std::string& key : archive.keys()) {
    const std::string name = prefix.empty() ? key : prefix + "." + key;
    torch::Tensor t;
    if (archive.try_read(key, t)) {
      out.emplace_back(name, t);
      continue;
    }
    torch::serialize::InputArchive child;
    if (archive.try_read(key, child)) readArchive(child, name, out);
  }
}

void mirrorArchive(torch::serialize::InputArchive& in, torch::serialize::OutputArchive& out, const std::string& prefix,
                   const std::map<std::string, torch::Tensor>& tensors, const std::string& source) {
  for (const std::string& key : in.keys()) {
    const std::string name = prefix.empty() ? key : prefix + "." + key;
    torch::Tensor t;
    if (in.try_read(key, t)) {
      const auto it = tensors.find(name);
      WINNAV_CHECK(it != tensors.end(), source, ": no tensor '", name, "' to write");
      out.write(key, it->second);
      continue;
    }
    torch::serialize::InputArchive child;
    if (in.try_read(key, child)) {
      torch::serialize::OutputArchive nested(out.compilation_unit());
      mirrorArchive(child, nested, name, tensors, source);
      out.write(key, nested);
    }
  }
}

}  // namespace

bool isTorchSaveFile(const std::filesystem::path& file) {
  const auto reader = openZip(file);
  return reader && reader->hasRecord("data.pkl") && !reader->hasRecord("constants.pkl");
}

NamedTensors readStateDict(const std::filesystem::path& file) {
  std::error_code ec;
  WINNAV_CHECK(std::filesystem::is_regular_file(file, ec), file.string(), ": no such state dict file");
  const auto reader = openZip(file);
  if (!reader) {
    std::ifstream in(file, std::ios::binary);
    const int first = in.get();
    WINNAV_CHECK(first != 0x80, file.string(),
                 ": torch.save's legacy format (torch < 1.6, or _use_new_zipfile_serialization=False); re-save it "
                 "with a current torch: torch.save(torch.load(f), f)");
    fail(file.string(), ": not a torch.save file (no zip archive)");
  }
  WINNAV_CHECK(reader->hasRecord("data.pkl"), file.string(), ": a zip archive without data.pkl, not a torch.save file");
  WINNAV_CHECK(!reader->hasRecord("constants.pkl"), file.string(),
               ": a TorchScript archive (torch.jit.save or a winnav checkpoint), not a torch.save state dict");
  NamedTensors out;
  try {
    auto [data, size] = reader->getRecord("data.pkl");
    Unpickler unpickler(file.string(), *reader, static_cast<const char*>(data.get()), size);
    const ValuePtr root = unpickler.run();
    std::set<std::string> seen;
    flatten(root, "", out, seen, file.string());
  } catch (const c10::Error& e) {
    fail(file.string(), ": damaged torch.save archive: ", e.what_without_backtrace());
  }
  WINNAV_CHECK(!out.empty(), file.string(), ": holds no tensors");
  return out;
}

void writeStateDict(const NamedTensors& tensors, const std::filesystem::path& file) {
  c10::Dict<std::string, at::Tensor> dict;
  for (const auto& [name, t] : tensors) {
    WINNAV_CHECK(!dict.contains(name), file.string(), ": the name '", name, "' is given twice");
    dict.insert(name, t.detach().cpu().contiguous());
  }
  const std::vector<char> bytes = torch::pickle_save(dict);
  writeFileAtomically(file, std::string_view(bytes.data(), bytes.size()));
}

NamedTensors readModuleArchive(const std::filesystem::path& file) {
  std::error_code ec;
  WINNAV_CHECK(std::filesystem::is_regular_file(file, ec), file.string(), ": no such checkpoint");
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(file.string());
  } catch (const c10::Error& e) {
    fail(file.string(), ": not a winnav checkpoint (a torch::save archive): ", e.what_without_backtrace());
  }
  NamedTensors out;
  readArchive(archive, "", out);
  WINNAV_CHECK(!out.empty(), file.string(), ": a checkpoint without tensors");
  return out;
}

void writeModuleArchiveLike(const std::filesystem::path& like, const NamedTensors& tensors,
                            const std::filesystem::path& file) {
  torch::serialize::InputArchive in;
  try {
    in.load_from(like.string());
  } catch (const c10::Error& e) {
    fail(like.string(), ": not a winnav checkpoint (a torch::save archive): ", e.what_without_backtrace());
  }
  std::map<std::string, torch::Tensor> byName(tensors.begin(), tensors.end());
  torch::serialize::OutputArchive out;
  mirrorArchive(in, out, "", byName, "writing " + file.string() + " like " + like.string());
  writeFileAtomically(file, archiveBytes(out));
}

std::string exportedAgentName(const std::string& ours) {
  static const std::string text = "text.";
  if (ours.rfind(text, 0) == 0) return "bert." + huggingFaceName(ours.substr(text.size()));
  return ours;
}

}  // namespace winnav::models

// engine/embedding/onnx_weights.cpp: protobuf wire-format reading of ONNX initializers.
#include "engine/embedding/onnx_weights.h"

#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string_view>

namespace lost3dsg {
namespace {

// Field numbers from onnx.proto (ModelProto, GraphProto, TensorProto, StringStringEntryProto).
constexpr uint32_t kModelGraph = 7;
constexpr uint32_t kGraphInitializer = 5;
constexpr uint32_t kTensorDims = 1;
constexpr uint32_t kTensorDataType = 2;
constexpr uint32_t kTensorName = 8;
constexpr uint32_t kTensorRawData = 9;
constexpr uint32_t kTensorExternalData = 13;
constexpr uint32_t kTensorDataLocation = 14;
constexpr uint32_t kEntryKey = 1;
constexpr uint32_t kEntryValue = 2;
constexpr uint64_t kDataLocationExternal = 1;

// Decodes the varint at data[pos] and moves pos past it; nullopt if truncated or over 10 bytes.
std::optional<uint64_t> decode_varint(std::string_view data, size_t& pos) {
  uint64_t value = 0;
  for (int shift = 0; shift < 64 && pos < data.size(); shift += 7) {
    const auto byte = static_cast<uint8_t>(data[pos++]);
    value |= static_cast<uint64_t>(byte & 0x7f) << shift;
    if ((byte & 0x80) == 0) return value;
  }
  return std::nullopt;
}

enum WireType : uint32_t { kVarint = 0, kFixed64 = 1, kLengthDelimited = 2, kFixed32 = 5 };

// One field of a protobuf message: its number, wire type and value (varint or bytes).
struct Field {
  uint32_t number = 0;
  uint32_t wire_type = 0;
  uint64_t varint = 0;
  std::string_view bytes;
};

// Reads the fields of one serialised message in order; reports defects through `fail`.
class MessageReader {
 public:
  MessageReader(std::string_view data, const std::filesystem::path& file, const char* what)
      : data_(data), file_(file), what_(what) {}

  // Reads the next field into `field`; false at the end of the message.
  bool next(Field& field) {
    if (pos_ == data_.size()) return false;
    const uint64_t key = read_varint();
    field.number = static_cast<uint32_t>(key >> 3);
    field.wire_type = static_cast<uint32_t>(key & 7);
    if (field.number == 0) fail("field number 0");
    switch (field.wire_type) {
      case kVarint:
        field.varint = read_varint();
        break;
      case kFixed64:
        field.bytes = take(8);
        break;
      case kFixed32:
        field.bytes = take(4);
        break;
      case kLengthDelimited:
        field.bytes = take(read_varint());
        break;
      default:
        fail("unsupported wire type " + std::to_string(field.wire_type));
    }
    return true;
  }

  [[noreturn]] void fail(const std::string& why) const {
    throw std::runtime_error(file_.string() + ": not a valid ONNX model (" + what_ + " at byte " +
                             std::to_string(pos_) + ": " + why + ")");
  }

 private:
  uint64_t read_varint() {
    const std::optional<uint64_t> value = decode_varint(data_, pos_);
    if (!value) fail("truncated or overlong varint");
    return *value;
  }

  std::string_view take(uint64_t count) {
    if (count > data_.size() - pos_) fail("truncated field of " + std::to_string(count) + " bytes");
    const std::string_view bytes = data_.substr(pos_, count);
    pos_ += count;
    return bytes;
  }

  std::string_view data_;
  const std::filesystem::path& file_;
  std::string what_;
  size_t pos_ = 0;
};

// Appends a packed or unpacked repeated int64 (TensorProto.dims).
void append_dims(const Field& field, const MessageReader& reader, std::vector<int64_t>& dims) {
  if (field.wire_type == kVarint) {
    dims.push_back(static_cast<int64_t>(field.varint));
    return;
  }
  if (field.wire_type != kLengthDelimited) reader.fail("dims with an unexpected wire type");
  size_t pos = 0;
  while (pos < field.bytes.size()) {
    const std::optional<uint64_t> dim = decode_varint(field.bytes, pos);
    if (!dim) reader.fail("bad packed dims");
    dims.push_back(static_cast<int64_t>(*dim));
  }
}

void require_length_delimited(const Field& field, const MessageReader& reader, const char* name) {
  if (field.wire_type != kLengthDelimited) {
    reader.fail(std::string(name) + " is not length-delimited");
  }
}

uint64_t parse_uint(const std::string& text, const std::string& key, const std::string& tensor,
                    const std::filesystem::path& file) {
  uint64_t value = 0;
  if (text.empty()) {
    throw std::runtime_error(file.string() + ": tensor '" + tensor + "': empty external " + key);
  }
  for (char c : text) {
    if (c < '0' || c > '9' || value > (UINT64_MAX - 9) / 10) {
      throw std::runtime_error(file.string() + ": tensor '" + tensor + "': external " + key + " '" +
                               text + "' is not a byte count");
    }
    value = value * 10 + static_cast<uint64_t>(c - '0');
  }
  return value;
}

OnnxTensor parse_tensor(std::string_view message, const std::filesystem::path& file) {
  OnnxTensor tensor;
  MessageReader reader(message, file, "initializer");
  Field field;
  bool location_external = false;
  std::vector<std::pair<std::string, std::string>> external_entries;
  while (reader.next(field)) {
    switch (field.number) {
      case kTensorDims:
        append_dims(field, reader, tensor.dims);
        break;
      case kTensorDataType:
        if (field.wire_type != kVarint) reader.fail("data_type is not a varint");
        tensor.data_type = static_cast<int32_t>(field.varint);
        break;
      case kTensorName:
        require_length_delimited(field, reader, "name");
        tensor.name = std::string(field.bytes);
        break;
      case kTensorRawData:
        require_length_delimited(field, reader, "raw_data");
        tensor.raw_data = std::string(field.bytes);
        break;
      case kTensorExternalData: {
        require_length_delimited(field, reader, "external_data");
        MessageReader entry_reader(field.bytes, file, "external_data entry");
        Field entry_field;
        std::pair<std::string, std::string> entry;
        while (entry_reader.next(entry_field)) {
          if (entry_field.wire_type != kLengthDelimited) continue;
          if (entry_field.number == kEntryKey) entry.first = std::string(entry_field.bytes);
          if (entry_field.number == kEntryValue) entry.second = std::string(entry_field.bytes);
        }
        external_entries.push_back(std::move(entry));
        break;
      }
      case kTensorDataLocation:
        if (field.wire_type != kVarint) reader.fail("data_location is not a varint");
        location_external = field.varint == kDataLocationExternal;
        break;
      default:
        break;  // typed data fields, doc strings, segments: not used by the models we read
    }
  }
  if (location_external || !external_entries.empty()) {
    OnnxExternalData external;
    for (const auto& [key, value] : external_entries) {
      if (key == "location") external.location = value;
      if (key == "offset") external.offset = parse_uint(value, key, tensor.name, file);
      if (key == "length") external.length = parse_uint(value, key, tensor.name, file);
    }
    if (external.location.empty()) {
      throw std::runtime_error(file.string() + ": tensor '" + tensor.name +
                               "' is external but has no location");
    }
    tensor.external = std::move(external);
  }
  return tensor;
}

std::string read_whole_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file.string() + ": cannot open");
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error(file.string() + ": read error");
  return data;
}

size_t element_size(int32_t data_type) {
  switch (static_cast<OnnxDataType>(data_type)) {
    case OnnxDataType::kFloat:
    case OnnxDataType::kInt32:
      return 4;
    case OnnxDataType::kUint8:
    case OnnxDataType::kInt8:
      return 1;
    case OnnxDataType::kInt64:
      return 8;
  }
  return 0;
}

}  // namespace

uint64_t OnnxTensor::element_count() const {
  uint64_t count = 1;
  for (int64_t d : dims) {
    if (d < 0 || (d != 0 && count > UINT64_MAX / static_cast<uint64_t>(d))) return UINT64_MAX;
    count *= static_cast<uint64_t>(d);
  }
  return count;
}

OnnxWeights::OnnxWeights(const std::filesystem::path& onnx_file) : file_(onnx_file) {
  if (!std::filesystem::is_regular_file(onnx_file)) {
    throw std::runtime_error(onnx_file.string() + ": no such file");
  }
  const std::string data = read_whole_file(onnx_file);
  MessageReader model(data, file_, "ModelProto");
  Field field;
  while (model.next(field)) {
    if (field.number != kModelGraph) continue;
    require_length_delimited(field, model, "graph");
    MessageReader graph(field.bytes, file_, "GraphProto");
    Field graph_field;
    while (graph.next(graph_field)) {
      if (graph_field.number != kGraphInitializer) continue;
      require_length_delimited(graph_field, graph, "initializer");
      tensors_.push_back(parse_tensor(graph_field.bytes, file_));
    }
  }
  if (tensors_.empty()) {
    throw std::runtime_error(file_.string() + ": not a valid ONNX model (no graph.initializer)");
  }
}

const OnnxTensor* OnnxWeights::find(const std::string& name) const {
  for (const OnnxTensor& tensor : tensors_) {
    if (tensor.name == name) return &tensor;
  }
  return nullptr;
}

const OnnxTensor& OnnxWeights::get(const std::string& name) const {
  const OnnxTensor* tensor = find(name);
  if (tensor == nullptr) {
    throw std::runtime_error(file_.string() + ": no initializer named '" + name + "'");
  }
  return *tensor;
}

std::string OnnxWeights::bytes(const OnnxTensor& tensor) const {
  const std::string where = file_.string() + ": tensor '" + tensor.name + "'";
  const size_t size_of = element_size(tensor.data_type);
  if (size_of == 0) {
    throw std::runtime_error(where + ": unsupported data type " + std::to_string(tensor.data_type));
  }
  const uint64_t count = tensor.element_count();
  if (count == UINT64_MAX || count > UINT64_MAX / size_of) {
    throw std::runtime_error(where + ": invalid dims");
  }
  const uint64_t expected = count * size_of;
  std::string data;
  if (tensor.raw_data) {
    data = *tensor.raw_data;
  } else if (tensor.external) {
    const std::filesystem::path location(tensor.external->location);
    for (const auto& part : location) {
      if (location.is_absolute() || part == "..") {
        throw std::runtime_error(where + ": external location '" + location.string() +
                                 "' leaves the model's folder");
      }
    }
    const std::filesystem::path data_file = file_.parent_path() / location;
    std::ifstream in(data_file, std::ios::binary | std::ios::ate);
    if (!in) throw std::runtime_error(where + ": cannot open external data " + data_file.string());
    const auto file_size = static_cast<uint64_t>(in.tellg());
    const uint64_t offset = tensor.external->offset;
    const uint64_t length =
        tensor.external->length.value_or(file_size >= offset ? file_size - offset : 0);
    if (offset > file_size || length > file_size - offset) {
      throw std::runtime_error(where + ": bytes " + std::to_string(offset) + "+" +
                               std::to_string(length) + " lie outside " + data_file.string() +
                               " (" + std::to_string(file_size) + " bytes; truncated?)");
    }
    if (length != expected) {
      throw std::runtime_error(where + ": external length " + std::to_string(length) +
                               " bytes, its dims need " + std::to_string(expected));
    }
    data.resize(length);
    in.seekg(static_cast<std::streamoff>(offset));
    if (!in.read(data.data(), static_cast<std::streamsize>(length))) {
      throw std::runtime_error(where + ": read error in " + data_file.string());
    }
  } else {
    throw std::runtime_error(where +
                             ": has neither raw_data nor external_data (typed data "
                             "fields are not supported)");
  }
  if (data.size() != expected) {
    throw std::runtime_error(where + ": " + std::to_string(data.size()) + " bytes, its dims need " +
                             std::to_string(expected));
  }
  return data;
}

}  // namespace lost3dsg

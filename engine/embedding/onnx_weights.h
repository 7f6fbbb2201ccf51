// engine/embedding/onnx_weights.h: the weight tensors (graph.initializer) of an ONNX model file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace lost3dsg {

//! ONNX TensorProto.DataType values this reader can size (others are listed but not read).
enum class OnnxDataType : int32_t { kFloat = 1, kUint8 = 2, kInt8 = 3, kInt32 = 6, kInt64 = 7 };

//! Where an externally stored tensor's bytes are: a file next to the model, a byte range in it.
struct OnnxExternalData {
  std::string location;            //!< file name relative to the .onnx file's folder
  uint64_t offset = 0;             //!< first byte in that file
  std::optional<uint64_t> length;  //!< byte count; absent means "to the end of the file"
};

//! One initializer: its name, shape, element type and where its bytes are.
struct OnnxTensor {
  std::string name;
  std::vector<int64_t> dims;                 //!< outermost first; empty for a scalar
  int32_t data_type = 0;                     //!< OnnxDataType value as stored in the file
  std::optional<std::string> raw_data;       //!< the bytes, when stored inside the .onnx file
  std::optional<OnnxExternalData> external;  //!< the location, when stored in a separate file

  //! Number of elements (product of dims; 1 for a scalar).
  uint64_t element_count() const;
};

//! The initializers of one .onnx file, read with a small hand-written protobuf parser (only the
//! fields ModelProto.graph -> GraphProto.initializer -> TensorProto are interpreted; everything
//! else, including the graph's nodes, is skipped).
//! Errors: a missing, truncated or non-protobuf file, or one without initializers, throws
//! std::runtime_error naming the file. Immutable after construction: safe to share across threads.
class OnnxWeights {
 public:
  //! Parses `onnx_file`. Throws std::runtime_error (message names the file) on any defect.
  explicit OnnxWeights(const std::filesystem::path& onnx_file);

  const std::filesystem::path& file() const { return file_; }
  const std::vector<OnnxTensor>& tensors() const { return tensors_; }

  //! The tensor called `name`, or nullptr.
  const OnnxTensor* find(const std::string& name) const;
  //! The tensor called `name`; throws std::runtime_error naming the tensor and file if absent.
  const OnnxTensor& get(const std::string& name) const;

  //! The tensor's bytes (inline or read from its external file), checked against its dims and
  //! element type. Throws std::runtime_error naming the tensor and file on a size mismatch, an
  //! external range outside its file, an unsupported element type, or data stored in typed fields
  //! (float_data, int32_data...) instead of raw_data.
  std::string bytes(const OnnxTensor& tensor) const;

 private:
  std::filesystem::path file_;
  std::vector<OnnxTensor> tensors_;
};

}  // namespace lost3dsg

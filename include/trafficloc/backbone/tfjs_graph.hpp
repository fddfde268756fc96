#pragma once
// A TF.js graph model (model.json + the weight files its manifest names) read into memory: the
// graph's nodes with their attributes, and the weights decoded to fp32 (float16 and uint8/16
// affine quantization expanded) or int32. Nothing is executed here; the importers walk the
// nodes. Malformed or truncated files raise trafficloc::Error naming the file.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace trafficloc::backbone {

struct TfjsAttr {
  std::string s;                     // "s" (base64-decoded)
  std::vector<int64_t> ints;         // "list": {"i": [...]}
  std::vector<std::string> strings;  // "list": {"s": [...]} (decoded)
  bool b = false;
  double f = 0;
  int64_t i = 0;
};

struct TfjsNode {
  std::string name, op;
  std::vector<std::string> inputs;
  std::map<std::string, TfjsAttr> attr;
  const TfjsAttr* find_attr(const std::string& key) const;
  // The attribute or an Error naming the node.
  const TfjsAttr& attribute(const std::string& key) const;
};

struct TfjsWeight {
  std::string name, dtype;        // dtype as stored in the manifest: float32, int32, ...
  std::vector<int64_t> shape;     // TF layout (conv: kh, kw, Cin, Cout; depthwise: kh, kw, C, 1)
  std::vector<float> values;      // float weights, decoded
  std::vector<int32_t> ints;      // int32 weights
  int64_t numel() const;
};

class TfjsGraph {
 public:
  // Reads the model JSON and the weight files of its manifest (paths relative to the JSON).
  static TfjsGraph load(const std::string& json_path);

  const std::string& source() const { return source_; }  // the JSON path, for messages
  const std::vector<TfjsNode>& nodes() const { return nodes_; }
  const TfjsNode* find_node(const std::string& name) const;
  const TfjsNode& node(const std::string& name) const;  // or an Error
  const TfjsWeight* find_weight(const std::string& name) const;
  const TfjsWeight& weight(const std::string& name) const;  // or an Error
  // The one node whose name starts with `prefix` and whose op is `op`, or an Error.
  const TfjsNode& unique_node(const std::string& prefix, const std::string& op) const;
  int64_t weight_values() const;  // elements in all weights

 private:
  std::string source_;
  std::vector<TfjsNode> nodes_;
  std::map<std::string, std::size_t> node_index_;
  std::map<std::string, TfjsWeight> weights_;
};

}  // namespace trafficloc::backbone

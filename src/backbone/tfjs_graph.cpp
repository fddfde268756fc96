#include "trafficloc/backbone/tfjs_graph.hpp"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "trafficloc/core/error.hpp"
#include "trafficloc/core/half.hpp"

namespace trafficloc::backbone {

using nlohmann::json;

namespace {

std::string base64_decode(const std::string& in, const std::string& where) {
  static const std::string chars = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  uint32_t acc = 0;
  int bits = 0;
  for (char c : in) {
    if (c == '=') break;
    const std::size_t v = chars.find(c);
    TL_CHECK(v != std::string::npos, where << ": bad base64 text '" << in << "'");
    acc = (acc << 6) | uint32_t(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(char((acc >> bits) & 0xffu));
    }
  }
  return out;
}

// TF.js writes 64-bit integers as strings.
int64_t as_int(const json& v, const std::string& where) {
  if (v.is_number_integer()) return v.get<int64_t>();
  TL_CHECK(v.is_string(), where << ": expected an integer, got " << v.dump());
  try {
    return std::stoll(v.get<std::string>());
  } catch (const std::exception&) {
    throw Error(where + ": expected an integer, got " + v.dump());
  }
}

TfjsAttr parse_attr(const json& a, const std::string& where) {
  TfjsAttr r;
  if (!a.is_object()) return r;
  if (a.contains("s") && a["s"].is_string()) r.s = base64_decode(a["s"].get<std::string>(), where);
  if (a.contains("b") && a["b"].is_boolean()) r.b = a["b"].get<bool>();
  if (a.contains("f") && a["f"].is_number()) r.f = a["f"].get<double>();
  if (a.contains("i")) r.i = as_int(a["i"], where);
  if (a.contains("list") && a["list"].is_object()) {
    const json& l = a["list"];
    if (l.contains("i") && l["i"].is_array())
      for (const json& v : l["i"]) r.ints.push_back(as_int(v, where));
    if (l.contains("s") && l["s"].is_array())
      for (const json& v : l["s"]) r.strings.push_back(base64_decode(v.get<std::string>(), where));
  }
  return r;
}

std::vector<char> read_file(const std::filesystem::path& p) {
  // A directory opens as a stream on Linux and then fails inside the read with an exception of
  // its own (found by the tfjs fuzz target: a manifest path naming a folder).
  std::error_code ec;
  TL_CHECK(!std::filesystem::exists(p, ec) || std::filesystem::is_regular_file(p, ec), p.string() << ": not a file");
  std::ifstream f(p, std::ios::binary);
  TL_CHECK(f, p.string() << ": cannot open");
  return std::vector<char>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

}  // namespace

const TfjsAttr* TfjsNode::find_attr(const std::string& key) const {
  const auto it = attr.find(key);
  return it == attr.end() ? nullptr : &it->second;
}

const TfjsAttr& TfjsNode::attribute(const std::string& key) const {
  const TfjsAttr* a = find_attr(key);
  TL_CHECK(a, "node '" << name << "' (" << op << ") has no attribute '" << key << "'");
  return *a;
}

int64_t TfjsWeight::numel() const {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

TfjsGraph TfjsGraph::load(const std::string& json_path) {
  TfjsGraph g;
  g.source_ = json_path;
  const std::vector<char> text = read_file(json_path);
  json doc;
  try {
    doc = json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {
    throw Error(json_path + ": not valid JSON (" + e.what() + ")");
  }
  try {
    TL_CHECK(doc.is_object() && doc.contains("modelTopology") && doc.contains("weightsManifest"),
             json_path << ": not a TF.js model (no modelTopology / weightsManifest)");
    TL_CHECK(doc.value("format", std::string("graph-model")) == "graph-model",
             json_path << ": format '" << doc["format"].get<std::string>() << "' is not a graph model");
    for (const json& n : doc["modelTopology"].at("node")) {
      TfjsNode node;
      node.name = n.at("name").get<std::string>();
      node.op = n.at("op").get<std::string>();
      if (n.contains("input"))
        for (const json& i : n["input"]) node.inputs.push_back(i.get<std::string>());
      if (n.contains("attr"))
        for (const auto& [k, v] : n["attr"].items()) node.attr[k] = parse_attr(v, json_path + ": node '" + node.name + "'");
      TL_CHECK(g.node_index_.emplace(node.name, g.nodes_.size()).second,
               json_path << ": node '" << node.name << "' appears twice");
      g.nodes_.push_back(std::move(node));
    }

    const std::filesystem::path dir = std::filesystem::path(json_path).parent_path();
    for (const json& group : doc["weightsManifest"]) {
      // A group's files are one byte stream, the weights laid out in manifest order.
      std::vector<char> data;
      std::string files;
      for (const json& p : group.at("paths")) {
        const std::vector<char> part = read_file(dir / p.get<std::string>());
        data.insert(data.end(), part.begin(), part.end());
        if (!files.empty()) files += '+';
        files += (dir / p.get<std::string>()).string();
      }
      std::size_t offset = 0;
      for (const json& w : group.at("weights")) {
        TfjsWeight t;
        t.name = w.at("name").get<std::string>();
        t.dtype = w.at("dtype").get<std::string>();
        for (const json& d : w.at("shape")) t.shape.push_back(as_int(d, json_path));
        // The element count, without overflow: it must fit the weight bytes (checked below).
        std::size_t n = 1;
        for (int64_t d : t.shape) {
          TL_CHECK(d >= 0, json_path << ": weight '" << t.name << "' has a negative dimension");
          TL_CHECK(d == 0 || n <= (std::size_t(1) << 40) / std::size_t(d),
                   json_path << ": weight '" << t.name << "' has an impossibly large shape");
          n *= std::size_t(d);
        }
        std::string stored = t.dtype;
        float scale = 1.f, minimum = 0.f;
        if (w.contains("quantization") && !w["quantization"].is_null()) {
          const json& q = w["quantization"];
          stored = q.at("dtype").get<std::string>();
          if (stored != "float16") {
            scale = q.at("scale").get<float>();
            minimum = q.at("min").get<float>();
          }
        }
        const std::size_t es = stored == "float16" || stored == "uint16" ? 2 : stored == "uint8" ? 1
                               : stored == "float32" || stored == "int32"   ? 4 : 0;
        TL_CHECK(es != 0, json_path << ": weight '" << t.name << "' is stored as unsupported dtype '" << stored << "'");
        TL_CHECK(t.dtype == "float32" || (t.dtype == "int32" && stored == "int32"),
                 json_path << ": weight '" << t.name << "' has unsupported dtype '" << t.dtype << "'");
        TL_CHECK(n <= (data.size() - offset) / es,
                 files << ": " << data.size() << " bytes, but the manifest of " << json_path << " needs more (weight '"
                       << t.name << "' ends at byte " << offset + n * es << "): truncated, or not this manifest's file?");
        const unsigned char* src = reinterpret_cast<const unsigned char*>(data.data()) + offset;
        if (t.dtype == "int32") {
          t.ints.resize(n);
          if (n) std::memcpy(t.ints.data(), src, n * 4);  // an empty vector's data() may be null
        } else {
          t.values.resize(n);
          for (std::size_t i = 0; i < n; ++i) {
            const unsigned char* b = src + i * es;
            float v;
            if (stored == "float16") v = half_to_float(uint16_t(b[0] | (b[1] << 8)));
            else if (stored == "float32") std::memcpy(&v, b, 4);
            else if (stored == "uint16") v = float(b[0] | (b[1] << 8)) * scale + minimum;
            else v = float(b[0]) * scale + minimum;
            TL_CHECK(std::isfinite(v), files << ": weight '" << t.name << "' element " << i
                                             << " is not finite: corrupt file?");
            t.values[i] = v;
          }
        }
        offset += n * es;
        const std::string name = t.name;
        TL_CHECK(g.weights_.emplace(name, std::move(t)).second, json_path << ": weight '" << name << "' appears twice");
      }
      TL_CHECK(offset == data.size(), files << ": " << data.size() << " bytes, but the manifest of " << json_path
                                            << " describes " << offset << ": wrong or damaged file?");
    }
  } catch (const json::exception& e) {
    throw Error(json_path + ": unexpected model JSON (" + e.what() + ")");
  }
  return g;
}

const TfjsNode* TfjsGraph::find_node(const std::string& name) const {
  const auto it = node_index_.find(name);
  return it == node_index_.end() ? nullptr : &nodes_[it->second];
}

const TfjsNode& TfjsGraph::node(const std::string& name) const {
  const TfjsNode* n = find_node(name);
  TL_CHECK(n, source_ << ": the graph has no node '" << name << "'");
  return *n;
}

const TfjsWeight* TfjsGraph::find_weight(const std::string& name) const {
  const auto it = weights_.find(name);
  return it == weights_.end() ? nullptr : &it->second;
}

const TfjsWeight& TfjsGraph::weight(const std::string& name) const {
  const TfjsWeight* w = find_weight(name);
  TL_CHECK(w, source_ << ": the graph has no weight '" << name << "'");
  return *w;
}

const TfjsNode& TfjsGraph::unique_node(const std::string& prefix, const std::string& op) const {
  const TfjsNode* found = nullptr;
  for (auto it = node_index_.lower_bound(prefix); it != node_index_.end() && it->first.compare(0, prefix.size(), prefix) == 0; ++it) {
    const TfjsNode& n = nodes_[it->second];
    if (n.op != op) continue;
    TL_CHECK(!found, source_ << ": more than one " << op << " node under '" << prefix << "'");
    found = &n;
  }
  TL_CHECK(found, source_ << ": no " << op << " node under '" << prefix << "'");
  return *found;
}

int64_t TfjsGraph::weight_values() const {
  int64_t n = 0;
  for (const auto& [name, w] : weights_) n += w.numel();
  return n;
}

}  // namespace trafficloc::backbone

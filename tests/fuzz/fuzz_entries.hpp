#pragma once
// The parsers a user's file reaches, as plain functions over a byte buffer: the libFuzzer
// targets (fuzz_*.cpp, built with -DTRAFFICLOC_FUZZ=ON) and the seed replay of the normal test
// suite (test_fuzz_replay.cpp) both call them. Each writes the bytes to a file in a private
// temporary folder and reads it back through the same function the commands use.
//
// Contract: an entry returns true when the file was accepted, false when the reader threw
// trafficloc::Error (the message is in last_error()). Anything else escaping (another exception
// type, a crash, a sanitizer report) is a bug in the parser.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace trafficloc::fuzz {

// The fuzz targets, by name: pcd, ply, image, dataset_json (entries_files.cpp, which needs
// only the geometry and io modules), model_file, tfjs (entries_models.cpp); all of them
// (targets.cpp).
const std::vector<std::string>& file_target_names();
const std::vector<std::string>& model_target_names();
const std::vector<std::string>& target_names();
// Runs the entry of a target (an unknown name throws std::invalid_argument).
bool run_target(const std::string& target, const std::uint8_t* data, std::size_t size);

// A map file as map.pcd / map.ply: the header checks, then PCL's reader (read_point_cloud).
bool parse_pcd(const std::uint8_t* data, std::size_t size);
bool parse_ply(const std::uint8_t* data, std::size_t size);
// An image (any format OpenCV decodes: PNG, JPEG, ...) through read_png, and the same bytes as a
// 16-bit depth PNG through read_depth_png. True when either accepted it.
bool parse_image(const std::uint8_t* data, std::size_t size);
// The same bytes as dataset.json (read_dataset_index) and as intersection.json
// (read_intersection_record). True when either accepted it.
bool parse_dataset_json(const std::uint8_t* data, std::size_t size);
// A model file (read_model_file). When it reads, its kind decides what follows, as in the
// commands: "weights" builds the network its config describes and loads the tensors
// (load_model, CPU backend; scratch-backbone configs within small bounds only, see
// kFuzzModelLimits in entries.cpp), "checkpoint" loads into the small reference model of
// tiny_checkpoint_model(), "prepared-map" is read as a prepared map (read_prepared_map, for
// the network input its header names, at most 2^14 each). A file whose trailing checksum does not match is then read a
// second time with the checksum repaired, so that mutations reach the header and the tensor
// table instead of stopping at the checksum.
bool parse_model_file(const std::uint8_t* data, std::size_t size);
// A TF.js graph model: the bytes up to the first NUL are the model JSON (written as
// centernet.json), the rest is the weight file "w.bin" beside it (the name the seeds'
// manifests use). Read by TfjsGraph::load and then imported as the MobileNetV3 backbone.
bool parse_tfjs(const std::uint8_t* data, std::size_t size);

// The message of the last trafficloc::Error an entry caught ("" after a success).
const std::string& last_error();

}  // namespace trafficloc::fuzz

#pragma once
// The babbling dataset on disk: a directory with
//   q.npy       float32 N x 7   joint angles [rad]
//   qdot.npy    float32 N x 7   joint velocities [rad/s]
//   images.npy  uint8   N x H x W  grayscale camera frames (0 = black, 255 = white)
//   meta.json   {"format": "maif-babble-1", "samples": N, "image_height": H, "image_width": W,
//                "sha256": hex SHA-256 of the bytes of q.npy, qdot.npy, images.npy concatenated in
//                that order (check: `cat q.npy qdot.npy images.npy | sha256sum`),
//                plus whatever the producer records: seed, joint ranges, camera, sample interval}
// All readable by numpy.load / json. The reader verifies everything and throws DatasetError with a
// one-line message naming the file and the problem.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace maif::nets {

struct DatasetError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline constexpr const char* dataset_format = "maif-babble-1";

struct Dataset {
  int height = 0, width = 0;
  std::vector<float> q;                // size() x 7, row-major
  std::vector<float> qdot;             // size() x 7, row-major
  std::vector<std::uint8_t> images;    // size() x height x width, row-major
  nlohmann::json meta = nlohmann::json::object();  // producer's fields (seed, ranges, camera, ...)
  std::string sha256;                  // filled by write_dataset / read_dataset

  std::size_t size() const { return q.size() / 7; }
  std::size_t image_size() const { return static_cast<std::size_t>(height) * width; }
  const std::uint8_t* image(std::size_t i) const { return images.data() + i * image_size(); }
  const float* joints(std::size_t i) const { return q.data() + 7 * i; }
};

// Checks the in-memory sizes agree, writes the four files and sets d.sha256 and the meta fields.
void write_dataset(const std::string& dir, Dataset& d);
Dataset read_dataset(const std::string& dir);

// The camera samples per pixel side its producer recorded (meta camera.supersampling, as `maif babble`
// writes it; 1 when absent, as in datasets from before the option); DatasetError outside 1..8.
int camera_supersampling(const Dataset& d);
// Whether the arm of the frames carried the Franka hand (meta hand, as `maif babble --hand` writes it;
// false when absent, as in datasets from before the option); DatasetError if it is not a boolean.
bool hand_attached(const Dataset& d);

// The same checks on the four files' contents already in memory (read_dataset reads them and calls
// this); `dir` names the dataset in error messages.
Dataset decode_dataset(const std::string& meta_json, const std::vector<std::byte>& q_npy,
                       const std::vector<std::byte>& qdot_npy, const std::vector<std::byte>& images_npy,
                       const std::string& dir);

}  // namespace maif::nets

#include "boogie/train/binary_io.hpp"

#include <zlib.h>

#include <fstream>
#include <iterator>
#include <random>

namespace boogie::train {

std::uint32_t crc32_of(const void* data, std::size_t n) {
  return static_cast<std::uint32_t>(::crc32(0L, static_cast<const Bytef*>(data), static_cast<uInt>(n)));
}

BinaryWriter::BinaryWriter(const char (&magic)[9], std::uint32_t version) {
  bytes_.append(magic, 8);
  put(version);
}

void BinaryWriter::put_string(const std::string& s) {
  put<std::uint64_t>(s.size());
  bytes_.append(s);
}

void BinaryWriter::put_matrix(const Matrix& m) {
  put<std::int64_t>(m.rows());
  put<std::int64_t>(m.cols());
  bytes_.append(reinterpret_cast<const char*>(m.data()), static_cast<std::size_t>(m.size()) * sizeof(double));
}

void BinaryWriter::put_mlp(const Mlp& net) {
  put_vector(net.sizes());
  put<std::uint8_t>(static_cast<std::uint8_t>(net.output()));
  for (std::size_t k = 0; k < net.layers(); ++k) {
    put_matrix(net.weights()[k]);
    put_matrix(net.biases()[k]);
  }
}

std::string BinaryWriter::finish() const {
  std::string out = bytes_;
  const std::uint32_t crc = crc32_of(out.data(), out.size());
  out.append(reinterpret_cast<const char*>(&crc), sizeof crc);
  return out;
}

BinaryReader::BinaryReader(const std::filesystem::path& path, const char (&magic)[9], std::uint32_t version, const std::string& what)
    : label_(what + " '" + path.string() + "'") {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("cannot be read");
  bytes_.assign(std::istreambuf_iterator<char>(in), {});
  check(magic, version);
}

BinaryReader BinaryReader::from_bytes(std::string bytes, const char (&magic)[9], std::uint32_t version, const std::string& label) {
  BinaryReader r(label);
  r.bytes_ = std::move(bytes);
  r.check(magic, version);
  return r;
}

void BinaryReader::check(const char (&magic)[9], std::uint32_t version) {
  if (bytes_.size() < 8 + 4 + 4) fail("is too short to be one");
  if (bytes_.compare(0, 8, magic, 8) != 0) fail("is not one (wrong magic number)");
  std::uint32_t stored = 0;
  std::memcpy(&stored, bytes_.data() + bytes_.size() - 4, 4);
  if (crc32_of(bytes_.data(), bytes_.size() - 4) != stored) fail("is corrupt (CRC-32 mismatch)");
  bytes_.resize(bytes_.size() - 4);
  at_ = 8;
  const auto v = get<std::uint32_t>();
  if (v != version) fail("has version " + std::to_string(v) + ", this build reads version " + std::to_string(version));
}

void BinaryReader::fail(const std::string& why) const { throw std::runtime_error(label_ + " " + why); }

std::string BinaryReader::get_string() {
  const auto n = get<std::uint64_t>();
  if (n > bytes_.size() - at_) fail("is truncated (a string runs past the end)");
  std::string s = bytes_.substr(at_, n);
  at_ += n;
  return s;
}

Matrix BinaryReader::get_matrix() {
  const auto rows = get<std::int64_t>();
  const auto cols = get<std::int64_t>();
  if (rows < 0 || cols < 0 || rows > 100000 || cols > 100000) fail("has a matrix of impossible size");
  const auto n = static_cast<std::size_t>(rows * cols);
  need(n * sizeof(double));
  Matrix m(rows, cols);
  if (n > 0) std::memcpy(m.data(), bytes_.data() + at_, n * sizeof(double));  // an empty matrix's data() is null: memcpy(null, .., 0) is UB
  at_ += n * sizeof(double);
  return m;
}

Mlp BinaryReader::get_mlp() {
  const std::vector<int> sizes = get_vector<int>();
  const auto output = static_cast<Output>(get<std::uint8_t>());
  if (sizes.size() < 2 || sizes.size() > 16) fail("has a network with " + std::to_string(sizes.size()) + " layer sizes");
  for (int s : sizes) {
    if (s < 1 || s > 100000) fail("has a layer of size " + std::to_string(s));
  }
  // The layers' matrices must be there before the network is built: sizes of 100000 would
  // otherwise allocate 80 GB for a file of a few bytes (found by tests/fuzz/fuzz_policy_file).
  std::size_t bytes = 0;
  for (std::size_t k = 0; k + 1 < sizes.size(); ++k) {
    const auto in = static_cast<std::size_t>(sizes[k]), out = static_cast<std::size_t>(sizes[k + 1]);
    bytes += 4 * sizeof(std::int64_t) + (out * in + out) * sizeof(double);  // rows and cols of W and b, then their values
  }
  need(bytes);
  std::mt19937_64 unused(0);
  Mlp net(sizes, output, unused);
  for (std::size_t k = 0; k < net.layers(); ++k) {
    Matrix w = get_matrix();
    Matrix b = get_matrix();
    if (w.rows() != net.weights()[k].rows() || w.cols() != net.weights()[k].cols() || b.rows() != net.biases()[k].size() || b.cols() != 1) {
      fail("has a layer whose weights do not match its sizes");
    }
    net.weights()[k] = w;
    net.biases()[k] = b;
  }
  return net;
}

void BinaryReader::get_mlp_into(Mlp& net) {
  const Mlp read = get_mlp();
  if (read.sizes() != net.sizes()) fail("has networks of other sizes than its configuration");
  net.weights() = read.weights();
  net.biases() = read.biases();
}

}  // namespace boogie::train

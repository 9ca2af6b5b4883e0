#pragma once
// A trained deterministic policy frozen for deployment: float weights laid out for the
// single-observation kernel (nn/detail/matvec.hpp), π(s) = c + h ⊙ f(MLP(s)).
//
//   FrozenPolicy policy(agent.actor(), agent.action_low(), agent.action_high());
//   io::write_file_atomic("policy.pggpm", policy.save());          // training side
//   ...
//   auto policy = FrozenPolicy::from_record(bytes, &status);       // target side
//   policy->act(observation, action);                              // float* → float*
//
// What it is: the actor's layers (any count up to kMaxLayers, any sizes, identity /
// ReLU / tanh) and an output affine map c + h ⊙ y, which for a DDPG actor is the tanh
// output scaled to the action bounds exactly as rl::DDPG::act does it
// (c = (high + low)/2, h = (high − low)/2, computed in double and rounded to float).
// A plain network freezes with c = 0, h = 1.
//
// Layout, chosen at freeze time: every layer with ≥ 16 outputs is stored as panels of
// 128 rows, each panel's columns contiguous and the rows padded with zeros to a multiple
// of 16; a layer with fewer outputs is stored row-major. All layers, biases, the affine
// map, two activation buffers and the gathered-input lists live in one 64-byte-aligned
// float block, so one act() streams the weights once, front to back, skipping the
// columns of hidden ReLU units that are inactive (zero) for this observation — about
// half of the weights of a 400-300 actor (set_skip_inactive). Weights below the
// smallest normal float are stored as zero (as DDPG::act, which runs with denormals
// flushed, reads them).
//
// The record ("POLI", version 1, io/binary.hpp's framing) stores the layer sizes, the
// activations, c, h and each layer's W (column-major, unpadded) and b — the logical
// network, not the packed layout — so a record survives a change of kernel layout.
// save → load → save is bit for bit.
//
// Embedded recipe
//   * Include only this header (it pulls Eigen/Core for the Ref overload, and
//     core/assert.hpp, io/binary.hpp for the training-side constructor and save()).
//     Nothing to link: header-only, float only, no libm beyond tanhf.
//   * Compiles and works with -fno-exceptions (a test proves it): use
//     from_record(), which reports failure as a PolicyStatus, never by throwing. The
//     throwing entry points (the MLP constructor, load(), save()) are for the training
//     side; with exceptions off their checks abort.
//   * Memory: from_record(record, &status) makes exactly one allocation (nothrow,
//     kOutOfMemory on failure). To control memory yourself, pass storage: a 64-byte
//     aligned float array of storage_floats({sizes...}) floats (constexpr, so it can be
//     a static array) or of required_storage(record) floats.
//   * act() allocates nothing, throws nothing, branches on nothing data-dependent and
//     writes only the policy's buffers: one policy per thread. Its loop counts follow
//     the number of active ReLU units; for a time independent of the data (hard
//     real-time budgets) call set_skip_inactive(false), which costs the dense time.

#include <Eigen/Core>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <new>
#include <optional>
#include <string>
#include <string_view>

#include "pggpm/core/assert.hpp"
#include "pggpm/io/binary.hpp"
#include "pggpm/nn/activation.hpp"
#include "pggpm/nn/detail/matvec.hpp"
#include "pggpm/nn/mlp.hpp"

namespace pggpm::nn {

/// Why a record was refused (or kOk).
enum class PolicyStatus : std::uint8_t {
  kOk = 0,
  kTruncated,           ///< shorter than its header or a field says
  kNotARecord,          ///< wrong magic
  kWrongType,           ///< a pggpm record, but not a policy ("POLI")
  kUnsupportedVersion,  ///< a policy record of another version
  kSizeMismatch,        ///< header payload length differs from the record's size
  kChecksumMismatch,    ///< corrupt
  kBadShape,            ///< layer count, sizes or a matrix's dimensions/scalar width invalid
  kBadValue,            ///< an unknown activation or a non-finite number
  kTrailingBytes,       ///< bytes after the last field
  kOutOfMemory,         ///< the one allocation failed
  kStorageTooSmall,     ///< caller-owned storage smaller than required_storage()
  kStorageMisaligned,   ///< caller-owned storage not 64-byte aligned
};

inline const char* policy_status_name(PolicyStatus s) {
  switch (s) {
    case PolicyStatus::kOk: return "ok";
    case PolicyStatus::kTruncated: return "truncated";
    case PolicyStatus::kNotARecord: return "not a pggpm record";
    case PolicyStatus::kWrongType: return "not a policy record";
    case PolicyStatus::kUnsupportedVersion: return "unsupported version";
    case PolicyStatus::kSizeMismatch: return "size mismatch (truncated or padded)";
    case PolicyStatus::kChecksumMismatch: return "checksum mismatch (corrupt)";
    case PolicyStatus::kBadShape: return "invalid shape";
    case PolicyStatus::kBadValue: return "invalid value";
    case PolicyStatus::kTrailingBytes: return "trailing bytes";
    case PolicyStatus::kOutOfMemory: return "out of memory";
    case PolicyStatus::kStorageTooSmall: return "storage too small";
    case PolicyStatus::kStorageMisaligned: return "storage not 64-byte aligned";
  }
  return "?";
}

class FrozenPolicy {
 public:
  static constexpr int kMaxLayers = 8;
  static constexpr int kMaxWidth = 1 << 20;      ///< largest layer size a record may hold
  static constexpr std::size_t kAlignment = 64;  ///< bytes, of caller-owned storage
  static constexpr char kTag[5] = "POLI";
  static constexpr std::uint32_t kVersion = 1;

  /// Floats of storage for a network of these sizes ({input, hidden..., output}); 0 for
  /// an invalid shape. constexpr: `alignas(64) static float s[storage_floats({3,400,300,1})];`
  static constexpr std::size_t storage_floats(std::initializer_list<int> sizes) {
    return storage_floats(sizes.begin(), static_cast<int>(sizes.size()));
  }
  static constexpr std::size_t storage_floats(const int* sizes, int count) {
    if (count < 2 || count > kMaxLayers + 1) return 0;
    for (int i = 0; i < count; ++i)
      if (sizes[i] < 1 || sizes[i] > kMaxWidth) return 0;
    std::size_t total = 0;
    int widest = 0, widest_input = 0;
    for (int l = 0; l + 1 < count; ++l) {
      total += segment(weight_floats(sizes[l], sizes[l + 1])) + segment(output_floats(sizes[l + 1]));
      if (output_floats(sizes[l + 1]) > widest) widest = output_floats(sizes[l + 1]);
      if (sizes[l] > widest_input) widest_input = sizes[l];
    }
    // Center, scale, two activation buffers, and the gathered inputs (columns, values).
    static_assert(sizeof(int) == sizeof(float), "the gather columns share the float block");
    return total + 2 * segment(static_cast<std::size_t>(sizes[count - 1])) + 2 * segment(widest) +
           2 * segment(widest_input);
  }

  /// Freezes a trained actor with the DDPG output map for these action bounds (training
  /// side: bad input is reported by PGGPM_ENSURE).
  FrozenPolicy(const MLP<float>& actor, const Eigen::VectorXd& action_low, const Eigen::VectorXd& action_high) {
    PGGPM_ENSURE(action_low.size() == actor.output_dim() && action_high.size() == actor.output_dim(),
                 "FrozenPolicy: %lld/%lld action bounds for a network with %lld outputs",
                 static_cast<long long>(action_low.size()), static_cast<long long>(action_high.size()),
                 static_cast<long long>(actor.output_dim()));
    PGGPM_ENSURE(action_low.allFinite() && action_high.allFinite() && (action_high.array() > action_low.array()).all(),
                 "FrozenPolicy: action bounds must be finite with high > low");
    const Eigen::VectorXf center = ((action_high + action_low) / 2).cast<float>();
    const Eigen::VectorXf scale = ((action_high - action_low) / 2).cast<float>();
    freeze(actor, center.data(), scale.data());
  }

  /// Freezes a network as it is (c = 0, h = 1).
  explicit FrozenPolicy(const MLP<float>& network) {
    const Eigen::VectorXf center = Eigen::VectorXf::Zero(network.output_dim());
    const Eigen::VectorXf scale = Eigen::VectorXf::Ones(network.output_dim());
    freeze(network, center.data(), scale.data());
  }

  /// Loads a record without throwing; on failure returns nullopt and sets *status.
  /// One (nothrow) allocation.
  static std::optional<FrozenPolicy> from_record(std::string_view record, PolicyStatus* status = nullptr) noexcept {
    return from_record_impl(record, nullptr, 0, status);
  }
  /// Loads a record into caller-owned storage (64-byte aligned, at least
  /// required_storage(record) floats), which must outlive the policy. No allocation.
  static std::optional<FrozenPolicy> from_record(std::string_view record, float* storage, std::size_t capacity,
                                                 PolicyStatus* status = nullptr) noexcept {
    if (storage == nullptr) return fail(status, PolicyStatus::kStorageTooSmall);
    return from_record_impl(record, storage, capacity, status);
  }
  /// Floats of storage a record needs (0 if it is invalid, with *status saying why).
  static std::size_t required_storage(std::string_view record, PolicyStatus* status = nullptr) noexcept {
    Parsed p;
    const PolicyStatus s = parse(record, p);
    if (status) *status = s;
    return s == PolicyStatus::kOk ? storage_floats(p.sizes, p.count) : 0;
  }
  /// Throwing convenience for the training side.
  static FrozenPolicy load(std::string_view record) {
    PolicyStatus s = PolicyStatus::kOk;
    auto p = from_record(record, &s);
    PGGPM_ENSURE(p.has_value(), "FrozenPolicy: cannot load record: %s", policy_status_name(s));
    return std::move(*p);
  }

  FrozenPolicy(const FrozenPolicy&) = delete;
  FrozenPolicy& operator=(const FrozenPolicy&) = delete;
  FrozenPolicy(FrozenPolicy&& o) noexcept { take(o); }
  FrozenPolicy& operator=(FrozenPolicy&& o) noexcept {
    if (this != &o) {
      release();
      take(o);
    }
    return *this;
  }
  ~FrozenPolicy() { release(); }

  /// action (action_dim floats) = π(observation (observation_dim floats)). No checks:
  /// the pointers must hold that many floats. Allocation-free, exception-free.
  void act(const float* observation, float* action) noexcept {
    const float* x = observation;
    for (int l = 0; l < num_layers_; ++l) {
      float* y = (l % 2 == 0) ? scratch_a_ : scratch_b_;
      detail::matvec_layer(layers_[l], x, y, gather_);
      x = y;
    }
    const int n = action_dim();
    for (int i = 0; i < n; ++i) action[i] = center_[i] + scale_[i] * x[i];
  }
  /// As above; returns false (and writes nothing) if a size is wrong.
  bool act(const Eigen::Ref<const Eigen::VectorXf>& observation, Eigen::Ref<Eigen::VectorXf> action) noexcept {
    if (observation.size() != observation_dim() || action.size() != action_dim()) return false;
    act(observation.data(), action.data());
    return true;
  }

  /// Skip the columns of inputs that are exactly zero (the default): layers after a ReLU
  /// then read only their active inputs' weights, about half of them. Exact (see
  /// nn/detail/matvec.hpp), but act()'s time then depends on how many units are active
  /// (never more than the dense time plus one pass over the inputs). false: every
  /// weight, every call, for a time that does not depend on the data.
  void set_skip_inactive(bool skip) noexcept {
    for (int l = 1; l < num_layers_; ++l)
      layers_[l].inputs = skip && hidden_ == Activation::kReLU ? detail::MatVecInputs::kNonZero
                                                               : detail::MatVecInputs::kAll;
  }
  bool skip_inactive() const noexcept {
    return num_layers_ > 1 && layers_[1].inputs == detail::MatVecInputs::kNonZero;
  }

  int observation_dim() const { return sizes_[0]; }
  int action_dim() const { return sizes_[num_layers_]; }
  int num_layers() const { return num_layers_; }
  /// Size l of {input, hidden..., output}.
  int size(int l) const { return sizes_[l]; }
  Activation hidden_activation() const { return hidden_; }
  Activation output_activation() const { return output_; }
  /// Layer l's W(i, j) and b(i), read back from the packed layout.
  float weight(int l, int i, int j) const {
    const detail::MatVecLayer& L = layers_[l];
    if (L.layout == detail::MatVecLayout::kRowMajor) return L.w[static_cast<std::size_t>(i) * L.in + j];
    const int r0 = i / detail::kPanelRows * detail::kPanelRows;
    const int rows = detail::padded_rows(L.out);
    const int panel_rows = rows - r0 < detail::kPanelRows ? rows - r0 : detail::kPanelRows;
    return L.w[static_cast<std::size_t>(r0) * L.in + static_cast<std::size_t>(j) * panel_rows + (i - r0)];
  }
  float bias(int l, int i) const { return layers_[l].b[i]; }
  float action_center(int i) const { return center_[i]; }
  float action_scale(int i) const { return scale_[i]; }
  /// Floats of storage in use, and whether this policy allocated it.
  std::size_t storage_size() const { return storage_floats(sizes_, num_layers_ + 1); }
  bool owns_storage() const { return owned_; }
  /// The packed weights of layer l (the kernel's view of them).
  const detail::MatVecLayer& packed_layer(int l) const { return layers_[l]; }

  /// The record described at the top of this header.
  std::string save() const {
    io::BinaryWriter w(kTag, kVersion);
    w.pod(static_cast<std::uint32_t>(num_layers_ + 1));
    for (int l = 0; l <= num_layers_; ++l) w.pod(static_cast<std::int32_t>(sizes_[l]));
    w.pod(static_cast<std::uint8_t>(hidden_));
    w.pod(static_cast<std::uint8_t>(output_));
    w.matrix(Eigen::Map<const Eigen::VectorXf>(center_, action_dim()));
    w.matrix(Eigen::Map<const Eigen::VectorXf>(scale_, action_dim()));
    for (int l = 0; l < num_layers_; ++l) {
      const int in = sizes_[l], out = sizes_[l + 1];
      Eigen::MatrixXf W(out, in);
      for (int j = 0; j < in; ++j)
        for (int i = 0; i < out; ++i) W(i, j) = weight(l, i, j);
      w.matrix(W);
      w.matrix(Eigen::Map<const Eigen::VectorXf>(layers_[l].b, out));
    }
    return w.finish();
  }

 private:
  FrozenPolicy() = default;

  // Floats of a layer's packed weights and of its output (bias, activation buffer).
  static constexpr std::size_t weight_floats(int in, int out) {
    return out >= detail::kMatVecLanes ? static_cast<std::size_t>(detail::padded_rows(out)) * in
                                       : static_cast<std::size_t>(out) * in;
  }
  static constexpr int output_floats(int out) { return out >= detail::kMatVecLanes ? detail::padded_rows(out) : out; }
  // Every segment starts on a 64-byte boundary.
  static constexpr std::size_t segment(std::size_t floats) {
    constexpr std::size_t per = kAlignment / sizeof(float);
    return (floats + per - 1) / per * per;
  }

  // A validated network: sizes, activations and, per layer, where W (column-major) and
  // b start (bytes, possibly unaligned, read with memcpy).
  struct Parsed {
    int count = 0;
    int sizes[kMaxLayers + 1] = {};
    Activation hidden = Activation::kIdentity, output = Activation::kIdentity;
    const char* center = nullptr;
    const char* scale = nullptr;
    const char* w[kMaxLayers] = {};
    const char* b[kMaxLayers] = {};
  };

  static float read_float(const char* p) {
    float v;
    std::memcpy(&v, p, sizeof v);
    return v;
  }
  static float flush_denormal(float v) { return std::fabs(v) < FLT_MIN ? 0.0f : v; }

  // A bounds-checked cursor over a payload; every read fails softly.
  struct Cursor {
    const char* p;
    std::size_t left;
    bool ok = true;
    template <class T>
    T pod() {
      T v{};
      if (left < sizeof(T)) {
        ok = false;
        return v;
      }
      std::memcpy(&v, p, sizeof(T));
      p += sizeof(T);
      left -= sizeof(T);
      return v;
    }
    // A float matrix of exactly rows × cols; returns its data (nullptr on failure).
    const char* matrix(std::int64_t rows, std::int64_t cols, PolicyStatus& status) {
      const auto r = pod<std::int64_t>(), c = pod<std::int64_t>();
      const auto width = pod<std::uint8_t>();
      if (!ok) return status = PolicyStatus::kTruncated, nullptr;
      if (r != rows || c != cols || width != sizeof(float)) return status = PolicyStatus::kBadShape, nullptr;
      const std::uint64_t bytes = static_cast<std::uint64_t>(r) * static_cast<std::uint64_t>(c) * sizeof(float);
      if (bytes > left) return ok = false, status = PolicyStatus::kTruncated, nullptr;
      const char* data = p;
      for (std::uint64_t k = 0; k < bytes; k += sizeof(float))
        if (!std::isfinite(read_float(data + k))) return status = PolicyStatus::kBadValue, nullptr;
      p += bytes;
      left -= bytes;
      return data;
    }
  };

  static PolicyStatus parse(std::string_view record, Parsed& out) noexcept {
    constexpr std::size_t header = io::kHeaderSize;
    if (record.size() < header + 8) return PolicyStatus::kTruncated;
    const char* d = record.data();
    if (std::memcmp(d, io::kMagic, sizeof(io::kMagic)) != 0) return PolicyStatus::kNotARecord;
    if (std::memcmp(d + 8, kTag, 4) != 0) return PolicyStatus::kWrongType;
    std::uint32_t version;
    std::uint64_t payload, stored;
    std::memcpy(&version, d + 12, 4);
    std::memcpy(&payload, d + 16, 8);
    if (version != kVersion) return PolicyStatus::kUnsupportedVersion;
    if (payload != record.size() - header - 8) return PolicyStatus::kSizeMismatch;
    std::memcpy(&stored, d + record.size() - 8, 8);
    if (stored != io::fnv1a64(d, record.size() - 8)) return PolicyStatus::kChecksumMismatch;

    Cursor c{d + header, static_cast<std::size_t>(payload)};
    const auto count = c.pod<std::uint32_t>();
    if (!c.ok) return PolicyStatus::kTruncated;
    if (count < 2 || count > kMaxLayers + 1) return PolicyStatus::kBadShape;
    out.count = static_cast<int>(count);
    for (int i = 0; i < out.count; ++i) {
      const auto s = c.pod<std::int32_t>();
      if (!c.ok) return PolicyStatus::kTruncated;
      if (s < 1 || s > kMaxWidth) return PolicyStatus::kBadShape;
      out.sizes[i] = s;
    }
    const auto hidden = c.pod<std::uint8_t>(), output = c.pod<std::uint8_t>();
    if (!c.ok) return PolicyStatus::kTruncated;
    if (hidden > 2 || output > 2) return PolicyStatus::kBadValue;
    out.hidden = static_cast<Activation>(hidden);
    out.output = static_cast<Activation>(output);
    PolicyStatus status = PolicyStatus::kOk;
    const int actions = out.sizes[out.count - 1];
    if (!(out.center = c.matrix(actions, 1, status))) return status;
    if (!(out.scale = c.matrix(actions, 1, status))) return status;
    for (int l = 0; l + 1 < out.count; ++l) {
      if (!(out.w[l] = c.matrix(out.sizes[l + 1], out.sizes[l], status))) return status;
      if (!(out.b[l] = c.matrix(out.sizes[l + 1], 1, status))) return status;
    }
    if (c.left != 0) return PolicyStatus::kTrailingBytes;
    return PolicyStatus::kOk;
  }

  static std::optional<FrozenPolicy> fail(PolicyStatus* status, PolicyStatus s) noexcept {
    if (status) *status = s;
    return std::nullopt;
  }

  static std::optional<FrozenPolicy> from_record_impl(std::string_view record, float* storage, std::size_t capacity,
                                                      PolicyStatus* status) noexcept {
    Parsed p;
    const PolicyStatus s = parse(record, p);
    if (s != PolicyStatus::kOk) return fail(status, s);
    FrozenPolicy policy;
    const PolicyStatus a = policy.attach(p.sizes, p.count, storage, capacity);
    if (a != PolicyStatus::kOk) return fail(status, a);
    policy.pack(p);
    if (status) *status = PolicyStatus::kOk;
    return std::optional<FrozenPolicy>(std::move(policy));
  }

  void freeze(const MLP<float>& net, const float* center, const float* scale) {
    PGGPM_ENSURE(net.num_layers() <= kMaxLayers, "FrozenPolicy: %d layers, at most %d", net.num_layers(), kMaxLayers);
    Parsed p;
    p.count = net.num_layers() + 1;
    for (int i = 0; i < p.count; ++i) p.sizes[i] = net.shape().sizes[i];
    p.hidden = net.shape().hidden_activation;
    p.output = net.shape().output_activation;
    p.center = reinterpret_cast<const char*>(center);
    p.scale = reinterpret_cast<const char*>(scale);
    for (int l = 0; l < net.num_layers(); ++l) {
      p.w[l] = reinterpret_cast<const char*>(net.weight(l).data());
      p.b[l] = reinterpret_cast<const char*>(net.bias(l).data());
    }
    PGGPM_ENSURE(net.parameters().allFinite(), "FrozenPolicy: the network's parameters contain NaN or infinity");
    const PolicyStatus s = attach(p.sizes, p.count, nullptr, 0);
    PGGPM_ENSURE(s == PolicyStatus::kOk, "FrozenPolicy: %s", policy_status_name(s));
    pack(p);
  }

  // Takes (or allocates) storage for this shape and lays out the layer views in it.
  PolicyStatus attach(const int* sizes, int count, float* storage, std::size_t capacity) noexcept {
    const std::size_t need = storage_floats(sizes, count);
    if (need == 0) return PolicyStatus::kBadShape;
    if (storage) {
      if (reinterpret_cast<std::uintptr_t>(storage) % kAlignment != 0) return PolicyStatus::kStorageMisaligned;
      if (capacity < need) return PolicyStatus::kStorageTooSmall;
      data_ = storage;
      owned_ = false;
    } else {
      data_ = static_cast<float*>(::operator new(need * sizeof(float), std::align_val_t{kAlignment}, std::nothrow));
      if (data_ == nullptr) return PolicyStatus::kOutOfMemory;
      owned_ = true;
    }
    std::memset(data_, 0, need * sizeof(float));  // padding rows and buffers are zero
    num_layers_ = count - 1;
    for (int i = 0; i < count; ++i) sizes_[i] = sizes[i];
    float* cursor = data_;
    int widest = 0, widest_input = 0;
    for (int l = 0; l < num_layers_; ++l) {
      const int in = sizes[l], out = sizes[l + 1];
      detail::MatVecLayer& L = layers_[l];
      L.in = in;
      L.out = out;
      L.layout = out >= detail::kMatVecLanes ? detail::MatVecLayout::kPackedPanels : detail::MatVecLayout::kRowMajor;
      L.w = cursor;
      cursor += segment(weight_floats(in, out));
      L.b = cursor;
      cursor += segment(output_floats(out));
      if (output_floats(out) > widest) widest = output_floats(out);
      if (in > widest_input) widest_input = in;
    }
    center_ = cursor;
    cursor += segment(static_cast<std::size_t>(action_dim()));
    scale_ = cursor;
    cursor += segment(static_cast<std::size_t>(action_dim()));
    scratch_a_ = cursor;
    cursor += segment(widest);
    scratch_b_ = cursor;
    cursor += segment(widest);
    for (int i = 0; i < widest_input; ++i) new (cursor + i) int(0);  // ints live in this part of the block
    gather_.column = std::launder(reinterpret_cast<int*>(cursor));
    cursor += segment(widest_input);
    gather_.value = cursor;
    return PolicyStatus::kOk;
  }

  // Copies a validated network into the packed layout (storage attached and zeroed).
  void pack(const Parsed& p) noexcept {
    hidden_ = p.hidden;
    output_ = p.output;
    for (int l = 0; l < num_layers_; ++l) {
      detail::MatVecLayer& L = layers_[l];
      L.activation = static_cast<detail::MatVecActivation>(l + 1 == num_layers_ ? output_ : hidden_);
      const int in = L.in, out = L.out;
      float* w = const_cast<float*>(L.w);
      float* b = const_cast<float*>(L.b);
      auto src = [&](int i, int j) {
        return flush_denormal(read_float(p.w[l] + (static_cast<std::size_t>(j) * out + i) * sizeof(float)));
      };
      if (L.layout == detail::MatVecLayout::kRowMajor) {
        for (int i = 0; i < out; ++i)
          for (int j = 0; j < in; ++j) w[static_cast<std::size_t>(i) * in + j] = src(i, j);
      } else {
        const int rows = detail::padded_rows(out);
        for (int r0 = 0; r0 < rows; r0 += detail::kPanelRows) {
          const int panel_rows = rows - r0 < detail::kPanelRows ? rows - r0 : detail::kPanelRows;
          float* panel = w + static_cast<std::size_t>(r0) * in;
          for (int j = 0; j < in; ++j)
            for (int k = 0; k < panel_rows && r0 + k < out; ++k)
              panel[static_cast<std::size_t>(j) * panel_rows + k] = src(r0 + k, j);
        }
      }
      for (int i = 0; i < out; ++i) b[i] = flush_denormal(read_float(p.b[l] + i * sizeof(float)));
    }
    set_skip_inactive(true);
    for (int i = 0; i < action_dim(); ++i) {
      center_[i] = read_float(p.center + i * sizeof(float));
      scale_[i] = read_float(p.scale + i * sizeof(float));
    }
  }

  void take(FrozenPolicy& o) noexcept {
    num_layers_ = o.num_layers_;
    for (int i = 0; i <= kMaxLayers; ++i) sizes_[i] = o.sizes_[i];
    for (int l = 0; l < kMaxLayers; ++l) layers_[l] = o.layers_[l];
    hidden_ = o.hidden_;
    output_ = o.output_;
    data_ = o.data_;
    owned_ = o.owned_;
    center_ = o.center_;
    scale_ = o.scale_;
    scratch_a_ = o.scratch_a_;
    scratch_b_ = o.scratch_b_;
    gather_ = o.gather_;
    o.data_ = nullptr;
    o.owned_ = false;
    o.num_layers_ = 0;
  }
  void release() noexcept {
    if (owned_ && data_) ::operator delete(data_, std::align_val_t{kAlignment});
    data_ = nullptr;
    owned_ = false;
  }

  int num_layers_ = 0;
  int sizes_[kMaxLayers + 1] = {};
  detail::MatVecLayer layers_[kMaxLayers] = {};
  Activation hidden_ = Activation::kIdentity, output_ = Activation::kIdentity;
  float* data_ = nullptr;
  bool owned_ = false;
  float* center_ = nullptr;
  float* scale_ = nullptr;
  float* scratch_a_ = nullptr;
  float* scratch_b_ = nullptr;
  detail::MatVecGather gather_;
};

}  // namespace pggpm::nn

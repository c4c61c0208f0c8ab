// The config of lslam-train: network shapes, optimiser, schedule and data. Defaults follow the
// LatentSLAM papers (shared/docs/REFERENCE.md, "Network shapes"): 64x64 RGB, conv encoder
// 16-32-64-128-256 with stride 2, LSTM prior of 200 units, 32-d latent, Adam lr 1e-4,
// sequences of 10, batches of 32. No libtorch in this header.
#pragma once

#include <string>
#include <vector>

#include "latentslam/io/flight.h"
#include "latentslam/util/config.h"

namespace lslam::train {

struct ModelOptions {
  int image_size = 64;  // square input, 32 ... 128
  int latent_size = 32;
  int action_size = 4;  // yaw, pitch, roll, thrust
  std::vector<int> encoder_channels = {16, 32, 64, 128, 256};
  int encoder_hidden = 200;  // linear layer after the conv stack
  int prior_hidden = 200;    // LSTM units
  std::vector<int> decoder_channels = {128, 64, 32, 16};
  double min_std = 1e-6;  // std = softplus(x) + min_std
  double leaky_slope = 0.02;
  // Frames are resized to image_size x image_size (area averaging), scaled to [0, 1], then
  // normalised as (x - pixel_mean) / pixel_std.
  double pixel_mean = 0.5;
  double pixel_std = 0.25;
};

struct OptimizerOptions {
  double lr = 1e-4;
  double beta1 = 0.9;
  double beta2 = 0.999;
  bool amsgrad = false;
  double grad_clip = 10.0;  // max global gradient norm; 0 disables clipping
};

// The place loss beside the free energy (place_loss.h): which frames of a flight its dead
// reckoning calls one place and which apart, and the loss's weight (0: off) and margin.
struct PlaceOptions {
  double weight = 0;        // added to the free energy as weight x loss; 0: no place loss
  double radius_m = 0.5;    // one place: within this distance ...
  double heading_deg = 30;  // ... and this heading of each other,
  double gap_s = 10;        // ... seen at least this long apart
  double far_m = 3;         // apart: further than this
  double margin = 0.5;      // the cosine distance pairs apart are pushed to
};

// How a step computes (compute_format.h; docs/training.md "Speed"): convolution weights stored
// channels_last or contiguous; the forward pass in fp32 or autocast to bf16.
enum class ConvLayout { kChannelsLast, kContiguous };
inline const config::Names<ConvLayout> kConvLayoutNames = {{ConvLayout::kChannelsLast, "channels_last"},
                                                           {ConvLayout::kContiguous, "contiguous"}};
enum class ForwardPrecision { kFp32, kBf16 };
inline const config::Names<ForwardPrecision> kForwardPrecisionNames = {{ForwardPrecision::kFp32, "fp32"},
                                                                       {ForwardPrecision::kBf16, "bf16"}};

struct TrainOptions {
  int epochs = 500;
  // Early stop: end when the validation free energy has not improved on its best for this many
  // epochs (0: run every epoch).
  int patience = 0;
  long long max_steps = 0;  // 0: run all epochs
  int batch_size = 32;
  int sequence_length = 10;
  double kl_weight = 1.0;
  double observation_std = 1.0;      // fixed std of the Gaussian pixel likelihood
  double val_fraction = 0.15;        // share of flights held out for validation (the last ones
                                     // given; at least one when there are two or more)
  int val_windows = 256;             // at most this many validation windows per epoch
  long long checkpoint_every = 500;  // steps
  long long log_every = 10;          // steps
  unsigned long long seed = 1;
  ConvLayout memory_format = ConvLayout::kChannelsLast;
  ForwardPrecision precision = ForwardPrecision::kFp32;
  // The most memory the training may be estimated to need (EstimateTrainingMemory), in GiB: a
  // config above it is refused before anything is allocated.
  double memory_budget_gib = 4;
  // Fine-tuning (initial_weights.h): the weights to start from, a training run folder or an
  // exported model.pt; empty: random weights.
  std::string init;
  OptimizerOptions optimizer;
  PlaceOptions place;
};

struct DataOptions {
  std::vector<std::string> flights;  // flight files; --data on the command line sets this
  bool stream = false;               // read each batch's frames from the files (frame_store.h)
};

struct TrainConfig {
  ModelOptions model;
  TrainOptions train;
  DataOptions data;
};

template <class V>
void VisitFields(V& v, ModelOptions& o) {
  v("image_size", o.image_size, config::Between(32, 128));
  v("latent_size", o.latent_size, config::Between(1, 4096));
  v("action_size", o.action_size, config::Between(1, 64));
  v("encoder_channels", o.encoder_channels, config::Between(1, 1024));
  v("encoder_hidden", o.encoder_hidden, config::Between(1, 16384));
  v("prior_hidden", o.prior_hidden, config::Between(1, 16384));
  v("decoder_channels", o.decoder_channels, config::Between(1, 1024));
  v("min_std", o.min_std, config::Between(0, 10));
  v("leaky_slope", o.leaky_slope, config::Between(0, 1));
  v("pixel_mean", o.pixel_mean, config::Between(0, 1));
  v("pixel_std", o.pixel_std, config::Between(1e-3, 10));
}

template <class V>
void VisitFields(V& v, OptimizerOptions& o) {
  v("lr", o.lr, config::Between(0, 1));
  v("beta1", o.beta1, config::Between(0, 0.99999));  // Adam needs beta < 1
  v("beta2", o.beta2, config::Between(0, 0.99999999));
  v("amsgrad", o.amsgrad);
  v("grad_clip", o.grad_clip, config::Between(0, 1e6));
}

template <class V>
void VisitFields(V& v, PlaceOptions& o) {
  v("weight", o.weight, config::Between(0, 1e9));
  v("radius_m", o.radius_m, config::Between(0, 100));
  v("heading_deg", o.heading_deg, config::Between(0, 180));
  v("gap_s", o.gap_s, config::Between(0, 1e6));
  v("far_m", o.far_m, config::Between(0, 1e6));
  v("margin", o.margin, config::Between(0, 2));
}

template <class V>
void VisitFields(V& v, TrainOptions& o) {
  v("epochs", o.epochs, config::Between(1, 1000000));
  v("patience", o.patience, config::Between(0, 1000000));
  v("max_steps", o.max_steps, config::Between(0, 1e12));
  v("batch_size", o.batch_size, config::Between(1, 4096));
  v("sequence_length", o.sequence_length, config::Between(2, 4096));
  v("kl_weight", o.kl_weight, config::Between(0, 1000));
  v("observation_std", o.observation_std, config::Between(1e-6, 1000));
  v("val_fraction", o.val_fraction, config::Between(0, 0.9));
  v("val_windows", o.val_windows, config::Between(1, 1000000));
  v("checkpoint_every", o.checkpoint_every, config::Between(1, 1e12));
  v("log_every", o.log_every, config::Between(1, 1e12));
  v("seed", o.seed, config::Between(0, config::kMaxSeed));
  v("memory_format", o.memory_format, kConvLayoutNames);
  v("precision", o.precision, kForwardPrecisionNames);
  v("memory_budget_gib", o.memory_budget_gib, config::Between(0.01, 1e6));
  v("init", o.init);
  v("optimizer", o.optimizer);
  v("place", o.place);
}

template <class V>
void VisitFields(V& v, DataOptions& o) {
  v("flights", o.flights);
  v("stream", o.stream);
}

template <class V>
void VisitFields(V& v, TrainConfig& c) {
  v("model", c.model);
  v("train", c.train);
  v("data", c.data);
}

// Checks what single fields cannot (run by every config::Parse, util/config.h): the image size
// must halve cleanly through the encoder's stride-2 convolutions, and the decoder needs one
// upsampling stage fewer than the encoder has layers (its last stage makes the RGB output).
void CheckFields(const config::Reader& r, const ModelOptions& m);
// The whole config: CheckTrainingBudget.
void CheckFields(const config::Reader& r, const TrainConfig& c);

// Throws DataError "<file>: /action: has N columns but model.action_size is M" on a mismatch. A
// flight without commands (the one kNoCommandsAction column: an imported public recording) is
// taken: it trains on zero commands, as the runtime runs a model on one.
void CheckFlightActions(const FlightReader& flight, const ModelOptions& model);

// What a training of this config needs, estimated from its sizes alone (docs/training.md):
// 32 bytes per parameter (the weights, their gradients and Adam's two moments, 16; the
// checkpoint serialised in memory, 12; Adam's temporaries), and 8 bytes per activation value of
// one step's batch x sequence_length frames (kept for the backward pass, matched there by its
// gradient).
struct TrainingMemory {
  int64_t parameters = 0;
  double activations_per_frame = 0;  // values kept per frame of a step
  double parameter_bytes = 0, activation_bytes = 0;
  double bytes() const { return parameter_bytes + activation_bytes; }
};
TrainingMemory EstimateTrainingMemory(const TrainConfig& c);

// Throws ConfigError naming the keys (and where the largest came from) when the estimate is
// above train.memory_budget_gib.
void CheckTrainingBudget(const TrainConfig& c, const config::Origin& origin);

// The keys a resumed run may change: how far it runs, how often it logs and checkpoints, how a
// step computes (not what), the memory budget, where the frames are read from (data.stream).
// Every other key (the model, the flights, the batch, the optimiser, the seed, ...) is the run's.
const std::vector<std::string>& ResumableKeys();

// Throws ConfigError "<where the new value came from>: <key path>: cannot change on --resume
// (<run_file> has A, now B); a resume may change only ..." for the first key outside
// ResumableKeys() whose value differs between the run's config and the resumed one.
void CheckResumeChanges(const TrainConfig& run, const std::string& run_file, const TrainConfig& resumed,
                        const config::Origin& resumed_origin);

// Load + Parse (which runs the CheckFields above) + train.init's existence; `origin`, when given, receives where
// each key came from.
TrainConfig LoadTrainConfig(const std::string& file, const std::vector<std::string>& sets,
                            config::Origin* origin = nullptr);

}  // namespace lslam::train

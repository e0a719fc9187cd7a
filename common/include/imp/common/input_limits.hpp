#pragma once
// The bounds every outside input is held to, in one place so that the readers, the tests and
// docs/input-limits.md agree. Each limit says why it has the value it has.

#include <cstddef>

namespace imp::limits {

/// Largest JSON file read (scene, experiment, trajectory spec, impedance, checkpoint, run
/// files). The largest legitimate one is a CMA-ES checkpoint: a covariance of n^2 numbers for
/// n <= kMaxPolicyWeights, about 25 bytes each as text -> 100 weights need 250 kB; 64 MiB
/// leaves room for policies two orders of magnitude larger and still fits in memory at once.
constexpr std::size_t kMaxJsonFileBytes = 64u << 20;

/// Deepest nesting of objects and arrays in any JSON document. The project's deepest
/// documents (an experiment holding a scene holding arms, joints, actuation) are 6 deep; the
/// limit is checked while parsing, before anything recursive (dump, copy, destruction) can
/// overflow the stack on a document nested 200000 deep.
constexpr std::size_t kMaxJsonDepth = 64;

/// Longest line of a recording (.jsonl) of imp-logger. Samples on the bus carry documents of
/// at most 1 MiB (the workers' limit), recorded as escaped JSON (at most 6 bytes a byte).
constexpr std::size_t kMaxRecordingLineBytes = 8u << 20;

/// Episode cost. 10^6 control steps is 4.6 hours at the paper's 60 Hz; the product with the
/// substeps bounds the physics steps of one episode (2 x 10^7 physics steps of the 3-link arm
/// take about 30 s of one core at the 1.5 us per step measured with `imp episode`, against
/// 1440 steps for the paper's episode), so that no scene
/// can make a worker spend hours or allocate the recorded steps of a day.
constexpr long long kMaxEpisodeSteps = 1000000;
constexpr long long kMaxSubsteps = 1000;
constexpr long long kMaxPhysicsStepsPerEpisode = 20000000;

/// Largest gain, damping or stiffness (kp in N m/rad, kd in N m s/rad, ...). The paper's gains
/// are below 10^3; past 10^9 a double-precision Bullet step at the smallest physics step
/// (10^-9 s) still stays finite, above it energies become inf/NaN (kp 1e308 did).
constexpr double kMaxGain = 1e9;

/// Learning budget (episodes) of one run, and the largest optimizer seed (2^53: a seed read
/// from JSON as a double stays exact).
constexpr long long kMaxBudget = 100000000;
constexpr long long kMaxSeed = 1LL << 53;

/// Most policy weights: the optimizers hold O(n^2) state (CMA-ES covariance, BOBYQA's model),
/// 10^4 weights is already 800 MB for one covariance.
constexpr std::size_t kMaxPolicyWeights = 10000;

}  // namespace imp::limits

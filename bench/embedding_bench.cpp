// bench/embedding_bench.cpp: MiniLM latency (one description, a frame of 10; with the dispatched
// and the portable kernel), load time, memory.
// Uses the installed model (data_dir()/models/all-MiniLM-L6-v2-q4.lmm), else converts the
// downloaded ONNX folder into a temporary file first. Single-threaded by construction.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "engine/embedding/minilm.h"
#include "engine/embedding/q4_kernel.h"

namespace {

namespace fs = std::filesystem;

// A typical VLM description: 20 tokens with [CLS] and [SEP].
const std::string kDescription =
    "a dark blue ceramic coffee mug with a chipped rim and a faded white logo on it";

const std::vector<std::string> kFrame = {
    "a dark blue ceramic coffee mug with a chipped rim and a faded white logo",
    "a hammer with a red wooden handle and a scratched steel head",
    "black gamepad with two analog sticks",
    "roll of grey duct tape, partly used",
    "silver laptop with a sticker on the lid",
    "a yellow banana with brown spots",
    "wooden chair with a woven seat",
    "a green glass bottle without a label",
    "white cardboard box with a shipping label",
    "a pair of black over-ear headphones"};

fs::path model_file() {
  static const fs::path file = [] {
    fs::path installed = lost3dsg::default_minilm_model_file();
    if (fs::exists(installed)) return installed;
    fs::path converted = fs::temp_directory_path() / "lost3dsg-embedding-bench.lmm";
    std::cerr << "embedding_bench: " << installed << " is absent; converting into " << converted
              << "\n";
    lost3dsg::convert_minilm_onnx(lost3dsg::default_minilm_onnx_dir(), converted);
    return converted;
  }();
  return file;
}

// The model with the kernel MiniLm::load picks on this machine (AVX2 if the CPU has it, unless
// LOST3DSG_NO_AVX2=1 is set for the whole run), or with the portable kernel forced, so that one
// run measures both.
enum class Kernel { kDispatched, kPortable };

lost3dsg::MiniLm& model(Kernel kernel = Kernel::kDispatched) {
  static const std::unique_ptr<lost3dsg::MiniLm> dispatched = lost3dsg::MiniLm::load(model_file());
  static const std::unique_ptr<lost3dsg::MiniLm> portable = [] {
    const char* old = std::getenv("LOST3DSG_NO_AVX2");
    const bool was_set = old != nullptr;
    const std::string saved = was_set ? old : "";
    ::setenv("LOST3DSG_NO_AVX2", "1", 1);  // read by MiniLm::load
    auto loaded = lost3dsg::MiniLm::load(model_file());
    if (was_set) {
      ::setenv("LOST3DSG_NO_AVX2", saved.c_str(), 1);
    } else {
      ::unsetenv("LOST3DSG_NO_AVX2");
    }
    return loaded;
  }();
  return kernel == Kernel::kPortable ? *portable : *dispatched;
}

const char* kernel_name(Kernel kernel) {
  return kernel == Kernel::kPortable ? "portable"
                                     : lost3dsg::q4_kernel_name(lost3dsg::choose_q4_kernel());
}

// Adds a "min" statistic to --benchmark_repetitions runs: on a shared machine the fastest run is
// the best estimate of the uncontended time.
void with_min(benchmark::internal::Benchmark* b) {
  b->ComputeStatistics(
      "min", [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); });
}

// Resident set size of this process, from /proc/self/statm.
double resident_mib() {
  std::ifstream statm("/proc/self/statm");
  long pages_total = 0, pages_resident = 0;
  statm >> pages_total >> pages_resident;
  return static_cast<double>(pages_resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) /
         (1024.0 * 1024.0);
}

void BM_EmbedOneDescription(benchmark::State& state, Kernel kernel) {
  const std::vector<std::string> texts = {kDescription};
  state.counters["tokens"] = static_cast<double>(model().tokenizer().encode(kDescription).size());
  state.SetLabel(kernel_name(kernel));
  for (auto _ : state) benchmark::DoNotOptimize(model(kernel).embed(texts));
}
BENCHMARK_CAPTURE(BM_EmbedOneDescription, dispatched, Kernel::kDispatched)
    ->Unit(benchmark::kMillisecond)
    ->Apply(with_min);
BENCHMARK_CAPTURE(BM_EmbedOneDescription, portable, Kernel::kPortable)
    ->Unit(benchmark::kMillisecond)
    ->Apply(with_min);

void BM_EmbedFrameOf10Detections(benchmark::State& state, Kernel kernel) {
  size_t tokens = 0;
  for (const auto& text : kFrame) tokens += model().tokenizer().encode(text).size();
  state.counters["tokens"] = static_cast<double>(tokens);
  state.SetLabel(kernel_name(kernel));
  for (auto _ : state) benchmark::DoNotOptimize(model(kernel).embed(kFrame));
  state.counters["texts/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 10, benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_EmbedFrameOf10Detections, dispatched, Kernel::kDispatched)
    ->Unit(benchmark::kMillisecond)
    ->Apply(with_min);
BENCHMARK_CAPTURE(BM_EmbedFrameOf10Detections, portable, Kernel::kPortable)
    ->Unit(benchmark::kMillisecond)
    ->Apply(with_min);

// The same ten texts, one call each: what batching saves.
void BM_EmbedFrameOneByOne(benchmark::State& state) {
  for (auto _ : state) {
    for (const auto& text : kFrame) benchmark::DoNotOptimize(model().embed({&text, 1}));
  }
}
BENCHMARK(BM_EmbedFrameOneByOne)->Unit(benchmark::kMillisecond)->Apply(with_min);

void BM_EmbedLongText512Tokens(benchmark::State& state) {
  std::string text;
  for (int i = 0; i < 600; ++i) text += "word ";
  const std::vector<std::string> texts = {text};
  for (auto _ : state) benchmark::DoNotOptimize(model().embed(texts));
}
BENCHMARK(BM_EmbedLongText512Tokens)->Unit(benchmark::kMillisecond)->Apply(with_min);

void BM_Tokenize(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(model().tokenizer().encode(kDescription));
}
BENCHMARK(BM_Tokenize)->Unit(benchmark::kMicrosecond)->Apply(with_min);

// Load: map, checks, vocabulary. The memory it costs is printed by main(), in a fresh process.
void BM_LoadModel(benchmark::State& state) {
  const fs::path file = model_file();
  for (auto _ : state) benchmark::DoNotOptimize(lost3dsg::MiniLm::load(file));
}
BENCHMARK(BM_LoadModel)->Unit(benchmark::kMillisecond)->Apply(with_min);

void BM_VerifyModelFile(benchmark::State& state) {
  for (auto _ : state) lost3dsg::MiniLm::verify(model_file());
}
BENCHMARK(BM_VerifyModelFile)->Unit(benchmark::kMillisecond)->Apply(with_min)->Iterations(5);

}  // namespace

int main(int argc, char** argv) {
  const fs::path file = model_file();
  const double before = resident_mib();
  auto loaded = lost3dsg::MiniLm::load(file);
  const double after_load = resident_mib();
  benchmark::DoNotOptimize(loaded->embed(kFrame));
  const double after_embed = resident_mib();
  std::cout << "resident memory: +" << after_load - before << " MiB after load, +"
            << after_embed - before << " MiB after embedding a frame of 10 (file "
            << fs::file_size(file) / (1024.0 * 1024.0) << " MiB, mapped)\n";
  loaded.reset();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

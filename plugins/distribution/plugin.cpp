/// Registration of the serial distribution module (one process); tpetra is plugins/distribution_tpetra.
#include "talus/distribution.hpp"
#include "talus/plugin.hpp"

namespace {
class Serial final : public talus::Distribution {
 public:
  static void declare(talus::ParamDecl&) {}
  explicit Serial(const talus::Params&) {}
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void sum(std::span<double>) const override {}
  void max(std::span<double>) const override {}
  void min(std::span<double>) const override {}
  std::vector<double> all_gather(std::span<const double> rows, std::size_t width,
                                 std::vector<std::size_t>& counts) const override {
    return impl_.all_gather(rows, width, counts);
  }
  std::vector<int> partition(std::span<const talus::Vec> p, std::span<const talus::Real> w) override {
    return impl_.partition(p, w);
  }
  std::vector<double> send(std::span<const double> rows, std::size_t width, std::span<const int> dest) override {
    return impl_.send(rows, width, dest);
  }
  std::size_t plan(std::span<const int> dest) override { return impl_.plan(dest); }
  void exchange(std::span<const double> rows, std::size_t width, std::span<double> received) override {
    impl_.exchange(rows, width, received);
  }

 private:
  talus::SerialDistribution impl_;
};
}  // namespace

TALUS_PLUGIN("distribution", "1.0.0") {
  registry.add<talus::Distribution, Serial>("serial", "one process: every particle is this process's");
}

// Zoltan2 geometric partitioning of points in the plane (compiled as C++17: see CMakeLists.txt).
#pragma GCC visibility push(default)
#include <Teuchos_Comm.hpp>
#include <Teuchos_ParameterList.hpp>
#include <Zoltan2_BasicVectorAdapter.hpp>
#include <Zoltan2_PartitioningProblem.hpp>
#pragma GCC visibility pop

#include <string>
#include <vector>

namespace talus::distribution {

std::vector<int> zoltan2_partition(const void* comm_ptr, const std::string& algorithm, double tolerance,
                                   const double* x, const double* y, const double* weights, std::size_t n) {
  const auto& comm = *static_cast<const Teuchos::RCP<const Teuchos::Comm<int>>*>(comm_ptr);
  using Types = Zoltan2::BasicUserTypes<double, int, long long>;
  using Adapter = Zoltan2::BasicVectorAdapter<Types>;
  // Zoltan2 wants global ids; the partition does not depend on them (only on coordinates and weights).
  long long first = 0, mine = static_cast<long long>(n);
  Teuchos::scan(*comm, Teuchos::REDUCE_SUM, 1, &mine, &first);
  first -= mine;
  std::vector<long long> gid(n);
  for (std::size_t i = 0; i < gid.size(); ++i) gid[i] = first + static_cast<long long>(i);
  std::vector<const double*> coords{x, y}, wts{weights};
  std::vector<int> cstr{1, 1}, wstr{1};
  Adapter adapter(static_cast<int>(n), gid.data(), coords, cstr, wts, wstr);
  Teuchos::ParameterList params;
  params.set("algorithm", algorithm);
  params.set("num_global_parts", comm->getSize());
  params.set("imbalance_tolerance", tolerance);
  Zoltan2::PartitioningProblem<Adapter> problem(&adapter, &params, comm);
  problem.solve();
  const auto* parts = problem.getSolution().getPartListView();
  return {parts, parts + n};
}

}  // namespace talus::distribution

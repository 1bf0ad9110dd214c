#pragma once
// The entries (i, j), i <= j, of a symmetric M x M matrix that some field of
// view of an ActionSet needs (both cells in one field of view), with where
// each is stored. TS-UnIK reads P and P^2 only there; on large grids the
// filter keeps the band of P^2 up to date at each update so a decision need
// not form it.
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "unik_search/core/action.hpp"

namespace unik {

class CovarianceBand {
 public:
  // Cells are grouped in blocks of consecutive cells; a block's region is the
  // cells after it it can share a field of view with, as contiguous spans of
  // cell indices (one per grid row), so every product is one small GEMM. A
  // block's values are a row-major (cells x region) matrix at `base`.
  struct Block {
    int first_cell = 0;
    int cells = 0;
    size_t base = 0;
    int region = 0;                // cells in the region
    std::vector<int> span_first;   // first cell index of each region row
    std::vector<int> span_length;  // cells in each region row
    std::vector<int> span_offset;  // column of each span within the region
  };

  explicit CovarianceBand(const ActionSet& actions);

  size_t size() const { return size_; }
  const std::vector<Block>& blocks() const { return blocks_; }
  const GridGeometry& grid() const { return grid_; }
  const FovParams& fov() const { return fov_; }
  // Storage index of (i, j), i <= j, both in one field of view.
  size_t index(int i, int j) const;
  bool sameLayout(const CovarianceBand& other) const {
    return grid_ == other.grid_ && fov_.half_angle_deg == other.fov_.half_angle_deg &&
           fov_.max_range_cells == other.fov_.max_range_cells;
  }

  // values = the band of P (full symmetric P).
  void gather(const Eigen::MatrixXd& p, std::vector<double>* values) const;
  // values = the band of P^2 = P^T P (full symmetric P).
  void square(const Eigen::MatrixXd& p, std::vector<double>* values) const;
  // values += the band of A B^T + B A^T + C D^T (all M x K), the change of
  // P^2 under a symmetric low-rank change of P.
  void addProducts(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const Eigen::MatrixXd& c,
                   const Eigen::MatrixXd& d, std::vector<double>* values) const;

 private:
  template <typename Fill>
  void forEachSpan(Fill fill) const;

  GridGeometry grid_;
  FovParams fov_;
  std::vector<Block> blocks_;
  std::vector<int> block_of_cell_;
  size_t size_ = 0;
};

}  // namespace unik

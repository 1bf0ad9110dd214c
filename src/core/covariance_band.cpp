#include "unik_search/core/covariance_band.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>

namespace unik {

namespace {
constexpr int kBlockCells = 8;  // cells per block on wide grids: one AVX-512 vector of doubles
using RowMajorMap = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>, 0,
                               Eigen::OuterStride<>>;
}  // namespace

CovarianceBand::CovarianceBand(const ActionSet& actions)
    : grid_(actions.grid()), fov_(actions.fovParams()) {
  int reach_rows = 0;  // max |dy| between two cells of one field of view
  int reach_cols = 0;  // max |dx|
  for (int id : actions.feasibleIds()) {
    const auto& rows = actions.fov(id);
    for (const FovCell& a : rows) {
      for (const FovCell& b : rows) {
        const CellCoord ca = grid_.coord(a.cell);
        const CellCoord cb = grid_.coord(b.cell);
        reach_cols = std::max(reach_cols, std::abs(ca.x - cb.x));
        reach_rows = std::max(reach_rows, std::abs(ca.y - cb.y));
      }
    }
  }
  block_of_cell_.assign(grid_.cellCount(), -1);
  // On narrow grids a block is a few whole grid rows and its region the whole
  // rows it can see: one contiguous index range, one GEMM per block with
  // enough rows to run near peak. On wide grids a block is a run of cells of
  // one row and its region only the reachable columns of the rows below.
  const bool whole_rows = grid_.width <= 2 * (kBlockCells + reach_cols);
  const int rows_per_block = whole_rows ? std::max(1, 64 / grid_.width) : 1;
  auto add_block = [&](int first_cell, int cells, int first_row, int last_row, int x0) {
    Block block;
    block.first_cell = first_cell;
    block.cells = cells;
    for (int yy = first_row; yy <= std::min(grid_.height - 1, last_row + reach_rows); ++yy) {
      // In the block's first row only cells from the block on pair with it (j >= i).
      int lo = 0;
      int hi = grid_.width - 1;
      if (yy == first_row) {
        lo = x0;
      } else if (!whole_rows) {
        lo = std::max(0, x0 - reach_cols);
      }
      if (!whole_rows) hi = std::min(grid_.width - 1, x0 + cells - 1 + reach_cols);
      block.span_first.push_back(grid_.index(lo, yy));
      block.span_length.push_back(hi - lo + 1);
      block.span_offset.push_back(block.region);
      block.region += hi - lo + 1;
    }
    block.base = size_;
    size_ += static_cast<size_t>(block.cells) * block.region;
    for (int c = 0; c < block.cells; ++c) block_of_cell_[block.first_cell + c] = static_cast<int>(blocks_.size());
    blocks_.push_back(std::move(block));
  };
  if (whole_rows) {
    for (int y = 0; y < grid_.height; y += rows_per_block) {
      const int last = std::min(grid_.height - 1, y + rows_per_block - 1);
      add_block(grid_.index(0, y), (last - y + 1) * grid_.width, y, last, 0);
    }
  } else {
    for (int y = 0; y < grid_.height; ++y) {
      for (int x0 = 0; x0 < grid_.width; x0 += kBlockCells) {
        add_block(grid_.index(x0, y), std::min(kBlockCells, grid_.width - x0), y, y, x0);
      }
    }
  }
  if (size_ >= UINT32_MAX) throw std::invalid_argument("grid too large for the covariance band");
}

size_t CovarianceBand::index(int i, int j) const {
  const Block& block = blocks_[block_of_cell_[i]];
  const int row = grid_.coord(j).y - grid_.coord(block.first_cell).y;
  if (row < 0 || row >= static_cast<int>(block.span_first.size())) {
    throw std::logic_error("covariance band misses a field-of-view pair");
  }
  const int col = j - block.span_first[row];
  if (col < 0 || col >= block.span_length[row]) {
    throw std::logic_error("covariance band misses a field-of-view pair");
  }
  return block.base + static_cast<size_t>(i - block.first_cell) * block.region + block.span_offset[row] + col;
}

// Calls fill(block, first region cell, length, offset in values) once per
// contiguous piece of each block's region.
template <typename Fill>
void CovarianceBand::forEachSpan(Fill fill) const {
  for (const Block& block : blocks_) {
    const int contiguous = block.span_first.back() + block.span_length.back() - block.span_first.front();
    if (contiguous == block.region) {
      fill(block, block.span_first.front(), block.region, block.base);
      continue;
    }
    for (size_t r = 0; r < block.span_first.size(); ++r) {
      fill(block, block.span_first[r], block.span_length[r], block.base + block.span_offset[r]);
    }
  }
}

void CovarianceBand::gather(const Eigen::MatrixXd& p, std::vector<double>* values) const {
  values->resize(size_);
  forEachSpan([&](const Block& block, int first, int length, size_t at) {
    RowMajorMap out(values->data() + at, block.cells, length, Eigen::OuterStride<>(block.region));
    out = p.block(first, block.first_cell, length, block.cells).transpose();
  });
}

void CovarianceBand::square(const Eigen::MatrixXd& p, std::vector<double>* values) const {
  values->resize(size_);
  // (P^2)(block, span) = P(:, block)^T P(:, span): the orientation Eigen's
  // kernels run fastest for these thin shapes.
  forEachSpan([&](const Block& block, int first, int length, size_t at) {
    RowMajorMap out(values->data() + at, block.cells, length, Eigen::OuterStride<>(block.region));
    out.noalias() = p.middleCols(block.first_cell, block.cells).transpose() * p.middleCols(first, length);
  });
}

void CovarianceBand::addProducts(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const Eigen::MatrixXd& c,
                                 const Eigen::MatrixXd& d, std::vector<double>* values) const {
  forEachSpan([&](const Block& block, int first, int length, size_t at) {
    RowMajorMap out(values->data() + at, block.cells, length, Eigen::OuterStride<>(block.region));
    const int i = block.first_cell;
    const int n = block.cells;
    out.noalias() += a.middleRows(i, n) * b.middleRows(first, length).transpose();
    out.noalias() += b.middleRows(i, n) * a.middleRows(first, length).transpose();
    out.noalias() += c.middleRows(i, n) * d.middleRows(first, length).transpose();
  });
}

}  // namespace unik

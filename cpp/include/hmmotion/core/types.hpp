// Scalar and matrix aliases shared by every hmmotion area.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace hmmotion {

using Scalar = double;
using Index = Eigen::Index;

using Vector = Eigen::VectorXd;
using RowVector = Eigen::RowVectorXd;
/// Column-major dense matrix (Eigen's default), used for small square things (K x K, D x D).
using Matrix = Eigen::MatrixXd;
/// Row-major dense matrix: the layout of a sequence (T x D, time down, dimensions across), numpy's default.
using MatrixR = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using VectorI = Eigen::Matrix<Index, Eigen::Dynamic, 1>;

/// A read-only view of one sequence (T x D, row-major). Cheap to copy; does not own its data.
using SeqView = Eigen::Map<const MatrixR>;
/// Many sequences of the same dimension D and possibly different lengths T_n.
using SeqList = std::vector<SeqView>;

/// View a row-major matrix as a sequence.
inline SeqView as_seq(const MatrixR& x) { return SeqView(x.data(), x.rows(), x.cols()); }

}  // namespace hmmotion

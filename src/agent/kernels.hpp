#pragma once

// Small dense kernels for the batched MLP passes. Internal to rampmerge_agent: only .cpp files of
// this module include it.
//
// Layout (measured, see bench/ddpg): activations are batch-major, column-major matrices, so one
// column holds one feature for the whole batch and a batch of 32 is two AVX-512 float registers.
// Every product of a forward or backward pass is one register-tiled kernel,
//   C.col(n)[rows] = epilogue(sum_k A.col(k)[rows] * b(k, n)),
// with b(k, n) = B[k * ldb + n] (kBTrans) or B[n * ldb + k]. The weight gradient reduces over the
// batch, so its delta is first transposed in registers and then runs through the same kernel.

#include <Eigen/Core>
#include <cstddef>

namespace rampmerge::agent::detail {

// __m512 and friends carry attributes that GCC drops (harmlessly) when they are template arguments.
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wignored-attributes"
#endif

template <class S>
using Packet = typename Eigen::internal::packet_traits<S>::type;

// The number of scalars in one SIMD register (1 without vectorisation).
template <class S>
inline constexpr int kPacketSize = Eigen::internal::unpacket_traits<Packet<S>>::size;

// Registers available for accumulators in a tile (the rest hold loads and broadcasts).
#if defined(EIGEN_VECTORIZE_AVX512)
inline constexpr int kAccumulatorRegisters = 24;
#elif defined(EIGEN_VECTORIZE_AVX) || defined(EIGEN_VECTORIZE_NEON)
inline constexpr int kAccumulatorRegisters = 12;
#else
inline constexpr int kAccumulatorRegisters = 8;
#endif

// Rounds n up to a multiple of m (m > 0).
constexpr int round_up(int n, int m) { return (n + m - 1) / m * m; }

// The widest column tile (a tuning knob; balanced tiles make 30 columns run as 3 x 10).
#ifndef RAMPMERGE_MAX_COL_TILE
#define RAMPMERGE_MAX_COL_TILE 12
#endif
inline constexpr int kMaxColTile = RAMPMERGE_MAX_COL_TILE;

// The tallest row tile, in packets (32 rows: a whole batch), and the column tile that goes with
// a row tile of RP packets.
template <class S>
inline constexpr int kRowPackets = (32 / kPacketSize<S> < 4) ? 32 / kPacketSize<S> : 4;
template <int RP>
inline constexpr int kColTile = (kAccumulatorRegisters / RP < kMaxColTile)
                                    ? kAccumulatorRegisters / RP
                                    : kMaxColTile;

// Plain store of the accumulators.
template <class S>
struct StoreEpilogue {
  S* c;
  int ldc;
  template <int RP>
  void operator()(int n, int r0, const Packet<S> (&acc)[RP]) const {
    for (int r = 0; r < RP; ++r) {
      Eigen::internal::pstoreu(c + static_cast<std::ptrdiff_t>(n) * ldc + r0 + r * kPacketSize<S>,
                               acc[r]);
    }
  }
};

// Adds the bias of column n, optionally applies ReLU, stores.
template <class S, bool kRelu>
struct BiasEpilogue {
  S* c;
  int ldc;
  const S* bias;
  template <int RP>
  void operator()(int n, int r0, const Packet<S> (&acc)[RP]) const {
    using Eigen::internal::padd;
    using Eigen::internal::pset1;
    const Packet<S> b = pset1<Packet<S>>(bias[n]);
    for (int r = 0; r < RP; ++r) {
      Packet<S> v = padd(acc[r], b);
      if constexpr (kRelu) v = Eigen::internal::pmax(v, pset1<Packet<S>>(S(0)));
      Eigen::internal::pstoreu(c + static_cast<std::ptrdiff_t>(n) * ldc + r0 + r * kPacketSize<S>,
                               v);
    }
  }
};

// Multiplies by the ReLU derivative of the layer below (1 where its activation h > 0), stores.
template <class S>
struct ReluMaskEpilogue {
  S* c;
  int ldc;
  const S* h;
  int ldh;
  template <int RP>
  void operator()(int n, int r0, const Packet<S> (&acc)[RP]) const {
    using Eigen::internal::pset1;
    const Packet<S> zero = pset1<Packet<S>>(S(0));
    for (int r = 0; r < RP; ++r) {
      const int row = r0 + r * kPacketSize<S>;
      const Packet<S> hv =
          Eigen::internal::ploadu<Packet<S>>(h + static_cast<std::ptrdiff_t>(n) * ldh + row);
      const Packet<S> v = Eigen::internal::pand(acc[r], Eigen::internal::pcmp_lt(zero, hv));
      Eigen::internal::pstoreu(c + static_cast<std::ptrdiff_t>(n) * ldc + row, v);
    }
  }
};

// One register tile: RP packets of rows from r0, T columns from n0, reduction length K.
template <class S, int RP, int T, bool kBTrans, class Epilogue>
inline void gemm_tile(int K, const S* a, int lda, const S* b, int ldb, int r0, int n0,
                      const Epilogue& epi) {
  using Eigen::internal::pmadd;
  using Eigen::internal::pset1;
  using P = Packet<S>;
  constexpr int PS = kPacketSize<S>;
  P acc[T][RP];
  for (int t = 0; t < T; ++t) {
    for (int r = 0; r < RP; ++r) acc[t][r] = pset1<P>(S(0));
  }
  const S* ak = a + r0;
  for (int k = 0; k < K; ++k, ak += lda) {
    P av[RP];
    for (int r = 0; r < RP; ++r) av[r] = Eigen::internal::ploadu<P>(ak + r * PS);
    for (int t = 0; t < T; ++t) {
      const S bv = kBTrans ? b[static_cast<std::ptrdiff_t>(k) * ldb + n0 + t]
                           : b[static_cast<std::ptrdiff_t>(n0 + t) * ldb + k];
      const P bp = pset1<P>(bv);
      for (int r = 0; r < RP; ++r) acc[t][r] = pmadd(av[r], bp, acc[t][r]);
    }
  }
  for (int t = 0; t < T; ++t) epi(n0 + t, r0, acc[t]);
}

// Calls f.template operator()<W>() for the runtime width w, 1 <= w <= Max.
template <int Max, class F>
inline void dispatch_width(int w, F&& f) {
  if constexpr (Max >= 1) {
    if (w == Max) {
      f.template operator()<Max>();
    } else {
      dispatch_width<Max - 1>(w, f);
    }
  }
}

// All columns for one row tile of RP packets, in tiles of equal width (N = 30 runs as 3 x 10,
// not 8 + 8 + 8 + 6).
template <class S, int RP, bool kBTrans, class Epilogue>
inline void gemm_row_block(int K, int N, const S* a, int lda, const S* b, int ldb, int r0,
                           const Epilogue& epi) {
  constexpr int kMax = kColTile<RP>;
  const int tiles = (N + kMax - 1) / kMax;
  const int width = (N + tiles - 1) / tiles;
  int n0 = 0;
  dispatch_width<kMax>(width, [&]<int W>() {
    for (; n0 + W <= N; n0 += W) gemm_tile<S, RP, W, kBTrans>(K, a, lda, b, ldb, r0, n0, epi);
  });
  if (n0 < N) {
    dispatch_width<kMax>(
        N - n0, [&]<int W>() { gemm_tile<S, RP, W, kBTrans>(K, a, lda, b, ldb, r0, n0, epi); });
  }
}

// The last cnt (< RP) row packets, dispatched to a tile of exactly that height.
template <class S, int RP, bool kBTrans, class Epilogue>
inline void gemm_row_tail(int cnt, int K, int N, const S* a, int lda, const S* b, int ldb, int r0,
                          const Epilogue& epi) {
  if constexpr (RP > 0) {
    if (cnt == RP) {
      gemm_row_block<S, RP, kBTrans>(K, N, a, lda, b, ldb, r0, epi);
    } else {
      gemm_row_tail<S, RP - 1, kBTrans>(cnt, K, N, a, lda, b, ldb, r0, epi);
    }
  }
}

// C(rows x N) = epilogue(A(rows x K) * op(B)). Precondition: rows is a multiple of kPacketSize<S>.
template <class S, bool kBTrans, class Epilogue>
void gemm(int rows, int K, int N, const S* a, int lda, const S* b, int ldb, const Epilogue& epi) {
  constexpr int RP = kRowPackets<S>;
  constexpr int PS = kPacketSize<S>;
  int r0 = 0;
  for (; r0 + RP * PS <= rows; r0 += RP * PS)
    gemm_row_block<S, RP, kBTrans>(K, N, a, lda, b, ldb, r0, epi);
  if (r0 < rows) gemm_row_tail<S, RP - 1, kBTrans>((rows - r0) / PS, K, N, a, lda, b, ldb, r0, epi);
}

// Transposes D (rows x n, leading dimension ldd) into DT: column j of DT (leading dimension ldt)
// receives row j of D, zero-padded to round_up(n, kPacketSize<S>).
// Precondition: rows is a multiple of kPacketSize<S>; ldt >= round_up(n, kPacketSize<S>).
template <class S>
void transpose_padded(int rows, int n, const S* d, int ldd, S* dt, int ldt) {
  constexpr int PS = kPacketSize<S>;
  if constexpr (PS == 1) {
    for (int j = 0; j < rows; ++j) {
      for (int o = 0; o < n; ++o) {
        dt[static_cast<std::ptrdiff_t>(j) * ldt + o] = d[static_cast<std::ptrdiff_t>(o) * ldd + j];
      }
    }
  } else {
    using P = Packet<S>;
    const int np = round_up(n, PS);
    for (int j0 = 0; j0 < rows; j0 += PS) {
      for (int o0 = 0; o0 < np; o0 += PS) {
        Eigen::internal::PacketBlock<P, PS> block;
        for (int q = 0; q < PS; ++q) {
          block.packet[q] =
              (o0 + q < n)
                  ? Eigen::internal::ploadu<P>(d + static_cast<std::ptrdiff_t>(o0 + q) * ldd + j0)
                  : Eigen::internal::pset1<P>(S(0));
        }
        Eigen::internal::ptranspose(block);
        for (int q = 0; q < PS; ++q) {
          Eigen::internal::pstoreu(dt + static_cast<std::ptrdiff_t>(j0 + q) * ldt + o0,
                                   block.packet[q]);
        }
      }
    }
  }
}

// Dot products of d with n columns of x: out[i] = sum_{j < rows} d[j] x[i * ldx + j].
// Precondition: rows is a multiple of kPacketSize<S>.
template <class S>
void dot_columns(int rows, int n, const S* d, const S* x, int ldx, S* out) {
  constexpr int PS = kPacketSize<S>;
  if constexpr (PS == 1) {
    for (int i = 0; i < n; ++i) {
      S acc = 0;
      for (int j = 0; j < rows; ++j) acc += d[j] * x[static_cast<std::ptrdiff_t>(i) * ldx + j];
      out[i] = acc;
    }
  } else {
    using P = Packet<S>;
    using Eigen::internal::padd;
    using Eigen::internal::ploadu;
    using Eigen::internal::pmadd;
    // PS columns at a time: accumulate along the batch, then one in-register transpose reduces all
    for (int i0 = 0; i0 < n; i0 += PS) {
      Eigen::internal::PacketBlock<P, PS> block;
      for (int q = 0; q < PS; ++q) {
        P acc = Eigen::internal::pset1<P>(S(0));
        if (i0 + q < n) {
          const S* xq = x + static_cast<std::ptrdiff_t>(i0 + q) * ldx;
          for (int r = 0; r < rows; r += PS) acc = pmadd(ploadu<P>(d + r), ploadu<P>(xq + r), acc);
        }
        block.packet[q] = acc;
      }
      Eigen::internal::ptranspose(block);
      P sum = block.packet[0];
      for (int q = 1; q < PS; ++q) sum = padd(sum, block.packet[q]);
      S lanes[PS];
      Eigen::internal::pstoreu(lanes, sum);
      for (int q = 0; q < PS && i0 + q < n; ++q) out[i0 + q] = lanes[q];
    }
  }
}

#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

}  // namespace rampmerge::agent::detail

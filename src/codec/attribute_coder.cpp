// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/codec/attribute_coder.h>
#include <pcl_ppss/codec/color_transform.h>
#include <pcl_ppss/codec/detail/byte_io.h>
#include <pcl_ppss/codec/detail/range_coder.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace pcl_ppss {
namespace codec {

using detail::AdaptiveBit;
using detail::RangeDecoder;
using detail::RangeEncoder;

namespace {

/** \brief The longest residual magnitude a chunk may code, in bits. */
constexpr unsigned int max_residual_bits = 40;
/** \brief The largest quantization index a decoded row may hold. */
constexpr std::int64_t max_attribute_index = std::int64_t{1} << 40;
/** \brief Classes of a row's spread (refine::predictLevelAttributes) over its channel's step: below
 * 1/2, 1, 2, and above (a base row, which has none: 0). */
constexpr std::size_t spread_classes = 4;
/** \brief Contexts of a residual: the previous row's magnitude class in the same channel (0, 1, more)
 * x whether the row's first channel (Y) had a non-zero residual (chroma channels only) x the row's
 * spread class. */
constexpr std::size_t residual_contexts = 6 * spread_classes;

/** \brief The adaptive models of one channel. */
struct ChannelModels
{
  explicit ChannelModels (detail::ModelAdaptation adaptation)
    : zero (detail::adaptiveBits<residual_contexts> (adaptation)),
      sign (detail::adaptiveBits<residual_contexts> (adaptation)),
      below (detail::adaptiveBits<max_residual_bits + 1> (adaptation))
  {
    length.fill (detail::adaptiveBits<max_residual_bits + 1> (adaptation));
  }

  std::array<AdaptiveBit, residual_contexts> zero, sign;
  std::array<std::array<AdaptiveBit, max_residual_bits + 1>, residual_contexts> length;
  std::array<AdaptiveBit, max_residual_bits + 1> below; ///< the bit below the leading one, per length
};

unsigned int
bitLength (std::uint64_t m)
{
  unsigned int b = 0;
  for (; m != 0; m >>= 1)
    ++b;
  return b;
}

/** \brief The spread class of a value \a spread of a channel with step \a step. */
std::size_t
spreadClass (double spread, double step)
{
  std::size_t k = 0;
  for (double limit = 0.5 * step; k + 1 < spread_classes && spread >= limit; limit *= 2.0)
    ++k;
  return k;
}

std::size_t
contextOf (std::size_t channel, std::int64_t previous, std::int64_t first, std::size_t spread)
{
  const std::size_t magnitude = previous == 0 ? 0 : (previous == 1 || previous == -1 ? 1 : 2);
  return magnitude + (channel > 0 && first != 0 ? 3 : 0) + 6 * spread;
}

/** \brief The spread class of channel \a c of row \a k (0 without a spread table). */
std::size_t
rowSpreadClass (const refine::AttributeTable* spread, const std::vector<ChannelQuantizer>& quantizers,
                std::size_t begin, std::size_t k, std::size_t c)
{
  return spread ? spreadClass (spread->row (k - begin)[c], quantizers[c].step) : 0;
}

void
encodeResidual (RangeEncoder& encoder, ChannelModels& models, std::size_t context, std::int64_t r)
{
  encoder.encode (models.zero[context], r == 0);
  if (r == 0)
    return;
  encoder.encode (models.sign[context], r < 0);
  const std::uint64_t m = static_cast<std::uint64_t> (r < 0 ? -r : r);
  const unsigned int b = bitLength (m);
  for (unsigned int j = 1; j < max_residual_bits && j <= b; ++j)
    encoder.encode (models.length[context][j], j < b);
  if (b < 2)
    return;
  encoder.encode (models.below[b], ((m >> (b - 2)) & 1u) != 0);
  unsigned int rest = b - 2;
  if (rest > 24)
  {
    encoder.encodeRaw (static_cast<std::uint32_t> (m >> 24) & ((1u << (rest - 24)) - 1u), rest - 24);
    rest = 24;
  }
  if (rest > 0)
    encoder.encodeRaw (static_cast<std::uint32_t> (m & ((std::uint64_t{1} << rest) - 1u)), rest);
}

std::int64_t
decodeResidual (RangeDecoder& decoder, ChannelModels& models, std::size_t context)
{
  if (decoder.decode (models.zero[context]))
    return 0;
  const bool negative = decoder.decode (models.sign[context]);
  unsigned int b = 1;
  while (b < max_residual_bits && decoder.decode (models.length[context][b]))
    ++b;
  std::uint64_t m = 1;
  if (b >= 2)
  {
    m = 2u | (decoder.decode (models.below[b]) ? 1u : 0u);
    unsigned int rest = b - 2;
    if (rest > 24)
    {
      m = (m << (rest - 24)) | decoder.decodeRaw (rest - 24);
      rest = 24;
    }
    if (rest > 0)
      m = (m << rest) | decoder.decodeRaw (rest);
  }
  const auto value = static_cast<std::int64_t> (m);
  return negative ? -value : value;
}

/** \brief Whether the rows [\a begin, \a end) of \a table (and \a targets, and the rows 0 .. end - begin
 * of \a spread, when given) exist, each with one channel per quantizer; false with \a error if not. */
bool
rowsFit (const std::vector<ChannelQuantizer>& quantizers, std::size_t begin, std::size_t end,
         const refine::AttributeTable& table, const refine::AttributeTable* targets,
         const refine::AttributeTable* spread, std::string& error)
{
  for (const refine::AttributeTable* t : {&table, targets, spread})
    if (t && t->channels != quantizers.size ())
    {
      error = std::to_string (quantizers.size ()) + " attribute quantizers for a table of " +
              std::to_string (t->channels) + " channels (one quantizer per channel)";
      return false;
    }
  if (!quantizers.empty () && (begin > end || end > table.size () || (targets && end > targets->size ()) ||
                               (spread && end - begin > spread->size ())))
  {
    error = "attribute rows [" + std::to_string (begin) + ", " + std::to_string (end) + ") beyond a table's rows";
    return false;
  }
  return true;
}

/** \brief The prediction of channel \a c of row \a k. */
double
predictionOf (const refine::AttributeTable& table, RowPrediction prediction, std::size_t begin, std::size_t k,
              std::size_t c)
{
  if (prediction == RowPrediction::InPlace)
    return table.row (k)[c];
  return k > begin ? table.row (k - 1)[c] : 0.0;
}

std::int32_t
clampedByte (float v)
{
  return static_cast<std::int32_t> (std::clamp (std::nearbyint (static_cast<double> (v)), 0.0, 255.0));
}

} // namespace

std::size_t
attributeChannels (AttributeKind kind)
{
  return kind == AttributeKind::Color ? 3 : (kind == AttributeKind::Intensity ? 1 : 0);
}

std::int64_t
ChannelQuantizer::index (double v) const
{
  const double limit = static_cast<double> (max_attribute_index) * step;
  if (!(v > -limit)) // and NaN
    v = std::isnan (v) ? 0.0 : -limit;
  v = std::min (v, limit);
  if (!integer)
    return static_cast<std::int64_t> (std::nearbyint (v / step));
  const auto x = static_cast<std::int64_t> (std::floor (v + 0.5));
  const auto s = static_cast<std::int64_t> (step);
  const std::int64_t shifted = x + (s - 1) / 2;
  return shifted >= 0 ? shifted / s : -((s - 1 - shifted) / s);
}

std::vector<ChannelQuantizer>
channelQuantizers (AttributeKind kind, unsigned int luma_error, unsigned int chroma_error, double intensity_error)
{
  if (kind == AttributeKind::Color)
  {
    const ChannelQuantizer luma{2.0 * luma_error + 1.0, true}, chroma{2.0 * chroma_error + 1.0, true};
    return {luma, chroma, chroma};
  }
  if (kind == AttributeKind::Intensity)
    return {ChannelQuantizer{2.0 * intensity_error, false}};
  return {};
}

refine::AttributeTable
toCodedChannels (AttributeKind kind, const refine::AttributeTable& table)
{
  if (kind != AttributeKind::Color)
    return table;
  refine::AttributeTable coded = table;
  for (std::size_t k = 0; k < table.size (); ++k)
  {
    const float* rgb = table.row (k);
    const YCoCg c = rgbToYCoCg (clampedByte (rgb[0]), clampedByte (rgb[1]), clampedByte (rgb[2]));
    float* out = coded.row (k);
    out[0] = static_cast<float> (c.y);
    out[1] = static_cast<float> (c.co);
    out[2] = static_cast<float> (c.cg);
  }
  return coded;
}

refine::AttributeTable
fromCodedChannels (AttributeKind kind, const refine::AttributeTable& coded)
{
  if (kind != AttributeKind::Color)
    return coded;
  refine::AttributeTable table = coded;
  for (std::size_t k = 0; k < coded.size (); ++k)
  {
    const float* in = coded.row (k);
    // A valid stream's values are within YCoCg-R's ranges (Y 0..255, Co and Cg -255..255); a corrupt
    // one's can be anything, so they are bounded before the conversion to int (NaN: 0).
    const auto bounded = [] (float v) {
      return static_cast<std::int32_t> (std::isfinite (v) ? std::clamp (v, -1024.0f, 1024.0f) : 0.0f);
    };
    YCoCg c;
    c.y = bounded (in[0]);
    c.co = bounded (in[1]);
    c.cg = bounded (in[2]);
    std::int32_t rgb[3];
    yCoCgToRgb (c, rgb);
    for (int i = 0; i < 3; ++i)
      table.row (k)[i] = static_cast<float> (std::clamp (rgb[i], 0, 255));
  }
  return table;
}

bool
encodeAttributeRows (const refine::AttributeTable& targets, const std::vector<ChannelQuantizer>& quantizers,
                     RowPrediction prediction, std::size_t begin, std::size_t end, refine::AttributeTable& table,
                     const refine::AttributeTable* spread, std::vector<std::uint8_t>& payload, std::string& error,
                     detail::ModelAdaptation adaptation)
{
  payload.clear ();
  if (!rowsFit (quantizers, begin, end, table, &targets, spread, error))
    return false;
  detail::ByteWriter (payload).u32 (static_cast<std::uint32_t> (end - begin));
  std::vector<std::uint8_t> coded;
  RangeEncoder encoder (coded);
  const std::size_t channels = quantizers.size ();
  std::vector<ChannelModels> models (channels, ChannelModels (adaptation));
  std::vector<std::int64_t> previous (channels, 0);
  for (std::size_t k = begin; k < end; ++k)
    for (std::size_t c = 0; c < channels; ++c)
    {
      const std::int64_t predicted = quantizers[c].index (predictionOf (table, prediction, begin, k, c));
      const std::int64_t q = quantizers[c].index (targets.row (k)[c]);
      const std::int64_t r = q - predicted;
      const std::size_t context =
        contextOf (c, previous[c], previous[0], rowSpreadClass (spread, quantizers, begin, k, c));
      encodeResidual (encoder, models[c], context, r);
      previous[c] = r;
      table.row (k)[c] = static_cast<float> (quantizers[c].value (q));
    }
  encoder.finish ();
  payload.insert (payload.end (), coded.begin (), coded.end ());
  return true;
}

bool
decodeAttributeRows (const std::uint8_t* payload, std::size_t size, const std::vector<ChannelQuantizer>& quantizers,
                     RowPrediction prediction, std::size_t begin, std::size_t end, refine::AttributeTable& table,
                     const refine::AttributeTable* spread, std::string& error, detail::ModelAdaptation adaptation)
{
  if (!rowsFit (quantizers, begin, end, table, nullptr, spread, error))
    return false;
  detail::ByteReader reader (payload, size);
  std::uint32_t rows = 0;
  if (!reader.u32 (rows) || rows != end - begin)
  {
    error = "an attribute chunk's row count does not match its points";
    return false;
  }
  RangeDecoder decoder (payload + reader.position (), reader.remaining ());
  const std::size_t channels = quantizers.size ();
  std::vector<ChannelModels> models (channels, ChannelModels (adaptation));
  std::vector<std::int64_t> previous (channels, 0);
  for (std::size_t k = begin; k < end; ++k)
    for (std::size_t c = 0; c < channels; ++c)
    {
      const std::int64_t predicted = quantizers[c].index (predictionOf (table, prediction, begin, k, c));
      const std::size_t context =
        contextOf (c, previous[c], previous[0], rowSpreadClass (spread, quantizers, begin, k, c));
      const std::int64_t r = decodeResidual (decoder, models[c], context);
      const std::int64_t q = predicted + r;
      if (decoder.overrun () > 0 || q > max_attribute_index || q < -max_attribute_index)
      {
        error = "an attribute chunk is corrupt (its residuals do not decode)";
        return false;
      }
      previous[c] = r;
      table.row (k)[c] = static_cast<float> (quantizers[c].value (q));
    }
  return true;
}

} // namespace codec
} // namespace pcl_ppss

#include "uav_id_filter.hpp"

#include <string>

#include <fastdds/dds/topic/IContentFilter.hpp>

namespace roundup::dds {

namespace {

// The content filter of the sensor readers: "uav_id = %0". Fast DDS's
// default SQL filter deserializes every sample into DynamicData for every
// reader, which cost ~100 ms per tick for 12 readers of sensor frames; all
// our keyed types start with `@key uint16 uav_id`, so this filter reads
// those two bytes of the serialized payload. Every roundup participant
// registers it, so filtering happens on the writer side.
class UavIdFilter final : public fdds::IContentFilter {
 public:
  explicit UavIdFilter(uint16_t id) : id_(id) {}
  void set(uint16_t id) { id_ = id; }
  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo&, const GUID_t&) const override {
    if (payload.length < 6) return true;
    const uint8_t kind = payload.data[1];  // representation identifier, low byte
    std::size_t offset = 4;                // XCDR1 / PLAIN_CDR2: first member right after the header
    if (kind == 0x08 || kind == 0x09)
      offset = 8;  // DELIMIT_CDR2: a 4-byte DHEADER first
    else if (kind > 0x09)
      return true;  // unknown representation: let it through
    if (payload.length < offset + 2) return true;
    const bool little = (kind & 1) != 0;
    const uint16_t v = little ? static_cast<uint16_t>(payload.data[offset] | (payload.data[offset + 1] << 8))
                              : static_cast<uint16_t>((payload.data[offset] << 8) | payload.data[offset + 1]);
    return v == id_;
  }

 private:
  uint16_t id_;
};

class UavIdFilterFactory : public fdds::IContentFilterFactory {
 public:
  ReturnCode_t create_content_filter(const char*, const char*, const fdds::TopicDataType*, const char* expression,
                                     const ParameterSeq& params, fdds::IContentFilter*& instance) override {
    if (params.length() != 1) return ReturnCode_t::RETCODE_BAD_PARAMETER;
    unsigned long id = 0;
    try {
      id = std::stoul(std::string(params[0]));
    } catch (...) {
      return ReturnCode_t::RETCODE_BAD_PARAMETER;
    }
    if (id > 0xFFFF) return ReturnCode_t::RETCODE_BAD_PARAMETER;
    if (expression == nullptr && instance != nullptr) {  // parameters update
      static_cast<UavIdFilter*>(instance)->set(static_cast<uint16_t>(id));
      return ReturnCode_t::RETCODE_OK;
    }
    instance = new UavIdFilter(static_cast<uint16_t>(id));
    return ReturnCode_t::RETCODE_OK;
  }
  ReturnCode_t delete_content_filter(const char*, fdds::IContentFilter* instance) override {
    delete static_cast<UavIdFilter*>(instance);
    return ReturnCode_t::RETCODE_OK;
  }
};

}  // namespace

fdds::IContentFilterFactory& uav_id_filter_factory() {
  static UavIdFilterFactory f;
  return f;
}

}  // namespace roundup::dds

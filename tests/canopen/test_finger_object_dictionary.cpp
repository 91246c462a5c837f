// The finger's object dictionary (firmware/canopen/finger_object_dictionary.hpp)
// through ObjectAccess, over a finger on the simulated plant (BasicHostSim):
// communication objects, every parameter, commit / image / store / restore /
// discard with their reasons, the application objects.
#include "firmware/canopen/finger_object_dictionary.hpp"

#include <gtest/gtest.h>

#include <optional>

#include "board/host_sim/host_sim.hpp"
#include "canopen_test_support.hpp"

namespace {

using namespace phalanx::canopen;
using namespace phalanx::canopen::test;
using phalanx::board::host_sim::HostSim;
using phalanx::firmware::FirmwareParams;
using phalanx::firmware::Mode;
using Dict = FingerObjectDictionary<HostSim::App, HostSim::Store>;
using P = FingerParameterObjects;

class Dictionary : public ::testing::Test {
 protected:
  void SetUp() override {
    boot_ = sim_.boot();
    make();
  }
  void make() {
    od_.reset();
    comm_.emplace(config_);
    od_.emplace(config_, sim_.app(), sim_.parameter_store(), *comm_, boot_);
  }
  void power_cycle() {
    od_.reset();
    boot_ = sim_.power_cycle();
    make();
  }
  std::uint32_t crc_of(const FirmwareParams& p) {
    phalanx::firmware::ImageBuffer<FirmwareParams> img{};
    phalanx::firmware::serialize(p, phalanx::firmware::kFirmwareParamsSchema, 0,
                                 std::span<std::uint8_t, img.size()>(img));
    return phalanx::firmware::detail::get_u32(img.data() + 16);
  }
  Bytes image_of(const FirmwareParams& p, std::uint16_t schema = phalanx::firmware::kFirmwareParamsSchema) {
    phalanx::firmware::ImageBuffer<FirmwareParams> img{};
    phalanx::firmware::serialize(p, schema, 0, std::span<std::uint8_t, img.size()>(img));
    return Bytes(img.begin(), img.end());
  }
  std::uint32_t u32(std::uint16_t i, std::uint8_t s) { return upload_u32(*od_, i, s); }
  const ParamEntry& entry(std::string_view name) {
    for (const ParamEntry& e : P::entries())
      if (P::name(e) == name) return e;
    ADD_FAILURE() << name;
    return P::entries()[0];
  }
  SdoAbort set(std::string_view name, float v) { return download(*od_, entry(name).index, entry(name).sub, f32(v)); }

  HostSim sim_{};
  phalanx::firmware::BootReport boot_{};
  CanopenNodeConfig config_{};
  std::optional<CommunicationObjects> comm_;
  std::optional<Dict> od_;
};

TEST_F(Dictionary, CommunicationObjects) {
  EXPECT_EQ(u32(0x1000, 0), 0U);
  EXPECT_EQ(u32(0x1001, 0), 0U);
  EXPECT_EQ(u32(0x1005, 0), 0x80U);
  EXPECT_EQ(upload_string(*od_, 0x1008, 0), "phalanx finger");
  EXPECT_EQ(upload_string(*od_, 0x1009, 0), "host_sim");
  EXPECT_EQ(upload_string(*od_, 0x100A, 0), std::string(kFirmwareVersionString));
  EXPECT_EQ(u32(0x1010, 0), 1U);
  EXPECT_EQ(u32(0x1010, 1), 1U);
  EXPECT_EQ(u32(0x1011, 1), 1U);
  EXPECT_EQ(u32(0x1014, 0), 0x81U);
  EXPECT_EQ(u32(0x1017, 0), 100U);
  EXPECT_EQ(u32(0x1018, 0), 4U);
  EXPECT_EQ(u32(0x1018, 1), 0U);
  EXPECT_EQ(u32(0x1018, 2), 1U);
  EXPECT_EQ(u32(0x1018, 3), (std::uint32_t{kFirmwareVersionMajor} << 16U) | kFirmwareVersionMinor);
  EXPECT_EQ(u32(0x1200, 1), 0x601U);
  EXPECT_EQ(u32(0x1200, 2), 0x581U);
  EXPECT_EQ(u32(0x1800, 1), 0x181U);
  EXPECT_EQ(u32(0x1A00, 1), 0x22000110U);
  EXPECT_EQ(u32(0x2100, 7), phalanx::firmware::kFirmwareParamsSchema);
  // sizes of uploads are the types' sizes
  std::uint32_t size = 0;
  EXPECT_EQ(od_->begin_upload(0x1017, 0, size), SdoAbort::none);
  EXPECT_EQ(size, 2U);
  EXPECT_EQ(od_->begin_upload(0x1001, 0, size), SdoAbort::none);
  EXPECT_EQ(size, 1U);
}

TEST_F(Dictionary, InfoMatchesTheObjectTable) {
  for (const ObjectDesc& o : kFixedObjects) {
    for (const SubDesc& s : o.subs) {
      const ObjectInfo i = od_->info(o.index, s.sub);
      EXPECT_EQ(i.status, SdoAbort::none) << std::hex << o.index;
      EXPECT_EQ(i.type, s.type) << std::hex << o.index;
      EXPECT_EQ(i.access, s.access) << std::hex << o.index;
      if (readable(s.access) && s.type != DataType::domain) {
        SdoAbort a = SdoAbort::none;
        (void)upload(*od_, o.index, s.sub, &a);
        EXPECT_EQ(a, SdoAbort::none) << std::hex << o.index << "/" << unsigned{s.sub};
      }
    }
  }
  EXPECT_EQ(od_->info(0x2101, 0).size, (phalanx::firmware::image_size_v<FirmwareParams>));
}

TEST_F(Dictionary, UnknownObjectsAndAccess) {
  SdoAbort a = SdoAbort::none;
  (void)upload(*od_, 0x1002, 0, &a);
  EXPECT_EQ(a, SdoAbort::no_object);
  (void)upload(*od_, 0x1018, 5, &a);
  EXPECT_EQ(a, SdoAbort::no_sub_index);
  (void)upload(*od_, 0x1800, 4, &a);
  EXPECT_EQ(a, SdoAbort::no_sub_index);
  (void)upload(*od_, static_cast<std::uint16_t>(0x2000 + P::kIndexCount), 1, &a);
  EXPECT_EQ(a, SdoAbort::no_object);
  (void)upload(*od_, 0x2000, 3, &a);
  EXPECT_EQ(a, SdoAbort::no_sub_index);
  (void)upload(*od_, 0x2100, 1, &a);
  EXPECT_EQ(a, SdoAbort::write_only);
  EXPECT_EQ(download(*od_, 0x1000, 0, le(1, 4)), SdoAbort::read_only);
  EXPECT_EQ(download(*od_, 0x1008, 0, Bytes{'x'}), SdoAbort::read_only);
  EXPECT_EQ(download(*od_, 0x2200, 1, le(1, 2)), SdoAbort::read_only);
  EXPECT_EQ(download(*od_, 0x1017, 0, le(1, 4)), SdoAbort::length_mismatch);
  EXPECT_EQ(download(*od_, 0x1005, 0, le(0x4000'0080U, 4)), SdoAbort::invalid_value);  // we do not produce SYNC
  EXPECT_EQ(download(*od_, 0x1005, 0, le(0x85, 4)), SdoAbort::none);
  EXPECT_EQ(u32(0x1005, 0), 0x85U);
  EXPECT_EQ(download(*od_, 0x1017, 0, le(250, 2)), SdoAbort::none);
  EXPECT_EQ(comm_->heartbeat.period_ms(), 250U);
}

TEST_F(Dictionary, EveryParameterReadsAndWritesTheStagingSet) {
  const std::uint32_t committed = u32(0x2100, 4);
  for (const ParamEntry& e : P::entries()) {
    SCOPED_TRACE(std::string(P::name(e)));
    EXPECT_EQ(u32(e.index, 0), P::find_group(e.index)->count);
    std::array<std::uint8_t, 4> def{};
    P::read(FirmwareParams{}, e, def);
    EXPECT_EQ(upload(*od_, e.index, e.sub), Bytes(def.begin(), def.begin() + e.size()));
    const ObjectInfo i = od_->info(e.index, e.sub);
    EXPECT_EQ(i.access, Access::rw);
    EXPECT_EQ(i.size, e.size());
    if (e.type == ParamType::real32) {
      EXPECT_EQ(download(*od_, e.index, e.sub, f32(e.meta.max * 2.0F + 1.0F)), SdoAbort::value_too_high);
      EXPECT_EQ(download(*od_, e.index, e.sub, f32(e.meta.min - 1.0F - std::abs(e.meta.min))), SdoAbort::value_too_low);
      EXPECT_EQ(download(*od_, e.index, e.sub, f32(__builtin_nanf(""))), SdoAbort::invalid_value);
      EXPECT_EQ(download(*od_, e.index, e.sub, Bytes{1}), SdoAbort::length_mismatch);
      EXPECT_EQ(upload(*od_, e.index, e.sub), Bytes(def.begin(), def.end()));  // unchanged
      const Bytes mid = f32(0.5F * (e.meta.min + e.meta.max));
      EXPECT_EQ(download(*od_, e.index, e.sub, mid), SdoAbort::none);
      EXPECT_EQ(upload(*od_, e.index, e.sub), mid);
    } else {
      const auto top = static_cast<std::uint8_t>(e.high_limit());
      EXPECT_EQ(download(*od_, e.index, e.sub, Bytes{static_cast<std::uint8_t>(top + 1U)}), SdoAbort::invalid_value);
      EXPECT_EQ(download(*od_, e.index, e.sub, Bytes{0}), SdoAbort::none);
      EXPECT_EQ(upload(*od_, e.index, e.sub), Bytes{0});
    }
  }
  // Only the staging set changed.
  EXPECT_EQ(u32(0x2100, 4), committed);
  EXPECT_NE(u32(0x2100, 6), committed);
  EXPECT_EQ(u32(0x2100, 5), 0U);
}

TEST_F(Dictionary, CommitRefusedWithTheReasonAndNothingChanges) {
  const std::uint32_t committed = u32(0x2100, 4);
  const std::uint32_t applied = u32(0x2100, 10);
  ASSERT_EQ(set("controller.sample_period", 0.002F), SdoAbort::none);  // in range, but not 1 / rate
  EXPECT_EQ(download(*od_, 0x2100, 1, Bytes{1}), SdoAbort::cannot_store);
  EXPECT_EQ(u32(0x2100, 2), 6U);  // ParamError::invalid
  EXPECT_EQ(upload_string(*od_, 0x2100, 3),
            // a cross-field rule; the field is unique in schema 6, so it is named in full
            "controller.sample_period: controller.sample_period must equal 1 / loop.rate_hz");
  EXPECT_EQ(u32(0x2100, 4), committed);
  EXPECT_EQ(u32(0x2100, 5), 0U);
  sim_.run(3);
  EXPECT_EQ(u32(0x2100, 10), applied);
  EXPECT_EQ(download(*od_, 0x2100, 1, Bytes{2}), SdoAbort::invalid_value);
  // discard: staging back to the committed set
  EXPECT_EQ(download(*od_, 0x2100, 8, Bytes{1}), SdoAbort::none);
  EXPECT_EQ(u32(0x2100, 6), committed);
  EXPECT_EQ(u32(0x2100, 2), 0U);
  EXPECT_EQ(upload_string(*od_, 0x2100, 3), "ok");
}

TEST_F(Dictionary, CommitIsAppliedByTheRunningLoopAtACycleBoundary) {
  sim_.set_keepalive(1);
  ASSERT_TRUE(sim_.submit(phalanx::firmware::Command::set_mode(Mode::run)).ok());
  sim_.run(20);
  ASSERT_EQ(sim_.app().mode(), Mode::run);
  const std::uint32_t applied = u32(0x2100, 10);
  ASSERT_EQ(set("controller.pd.distal.kp", 7.5F), SdoAbort::none);
  ASSERT_EQ(set("controller.pd.base.kd", 0.3F), SdoAbort::none);
  const std::uint32_t staging = u32(0x2100, 6);
  EXPECT_EQ(download(*od_, 0x2100, 1, Bytes{1}), SdoAbort::none);
  EXPECT_EQ(u32(0x2100, 2), 0U);
  EXPECT_EQ(u32(0x2100, 4), staging);
  EXPECT_EQ(u32(0x2100, 5), 1U);  // waits for the loop
  EXPECT_EQ(sim_.app().active_parameters().controller.pd.distal.kp, FirmwareParams{}.controller.pd.distal.kp);
  sim_.cycle();  // the boundary: both fields at once
  EXPECT_EQ(u32(0x2100, 5), 0U);
  EXPECT_EQ(u32(0x2100, 10), applied + 1U);
  EXPECT_EQ(sim_.app().active_parameters().controller.pd.distal.kp, 7.5F);
  EXPECT_EQ(sim_.app().active_parameters().controller.pd.base.kd, 0.3F);
  EXPECT_EQ(sim_.app().mode(), Mode::run);
}

TEST_F(Dictionary, ImageReadIsTheCommittedSet) {
  const Bytes img = upload(*od_, 0x2101, 0);
  EXPECT_EQ(img, image_of(sim_.app().parameters().last_committed()));
  EXPECT_EQ(phalanx::firmware::detail::get_u32(img.data() + 16), u32(0x2100, 4));
  ASSERT_EQ(set("loop.rate_hz", 500.0F), SdoAbort::none);
  EXPECT_EQ(upload(*od_, 0x2101, 0), img);  // committed unchanged
  EXPECT_NE(upload(*od_, 0x2102, 0), img);  // staging
}

TEST_F(Dictionary, ImageWriteRefusedWithStagingUntouched) {
  FirmwareParams p{};
  p.controller.pd.base.kp = 9.0F;
  const std::uint32_t staging = u32(0x2100, 6);
  Bytes bad_crc = image_of(p);
  bad_crc[phalanx::firmware::kImageHeaderSize + 3] ^= 0x01U;
  EXPECT_EQ(download(*od_, 0x2101, 0, bad_crc), SdoAbort::cannot_store);
  EXPECT_EQ(u32(0x2100, 2), 4U);  // bad_crc
  EXPECT_EQ(upload_string(*od_, 0x2100, 3), "payload: payload CRC mismatch");
  EXPECT_EQ(u32(0x2100, 6), staging);
  EXPECT_EQ(download(*od_, 0x2101, 0, image_of(p, phalanx::firmware::kFirmwareParamsSchema + 1)),
            SdoAbort::cannot_store);
  EXPECT_EQ(u32(0x2100, 2), 2U);  // wrong_schema
  EXPECT_EQ(u32(0x2100, 6), staging);
  Bytes short_image = image_of(p);
  short_image.pop_back();
  EXPECT_EQ(download(*od_, 0x2101, 0, short_image), SdoAbort::cannot_store);
  EXPECT_EQ(u32(0x2100, 2), 3U);  // bad_length
  FirmwareParams invalid{};
  invalid.loop.rate_hz = 2000.0F;  // sample_period no longer 1 / rate
  EXPECT_EQ(download(*od_, 0x2101, 0, image_of(invalid)), SdoAbort::cannot_store);
  EXPECT_EQ(u32(0x2100, 2), 6U);
  EXPECT_EQ(u32(0x2100, 6), staging);
  // a good image replaces the staging set; commit takes it
  EXPECT_EQ(download(*od_, 0x2101, 0, image_of(p)), SdoAbort::none);
  EXPECT_EQ(u32(0x2100, 2), 0U);
  EXPECT_EQ(u32(0x2100, 6), crc_of(p));
  EXPECT_EQ(upload(*od_, 0x2102, 0), image_of(p));
  EXPECT_EQ(download(*od_, 0x2100, 1, Bytes{1}), SdoAbort::none);
  EXPECT_EQ(u32(0x2100, 4), crc_of(p));
}

TEST_F(Dictionary, StoreAndRebootKeepsTheSet) {
  EXPECT_EQ(u32(0x2100, 9), 0U);  // nothing stored: defaults
  ASSERT_EQ(set("safety.temperature_max", 70.0F), SdoAbort::none);
  ASSERT_EQ(download(*od_, 0x2100, 1, Bytes{1}), SdoAbort::none);
  const std::uint32_t crc = u32(0x2100, 4);
  EXPECT_EQ(download(*od_, 0x1010, 1, le(0x12345678, 4)), SdoAbort::cannot_store);  // wrong signature
  EXPECT_EQ(u32(0x2100, 9), 0U);
  EXPECT_EQ(download(*od_, 0x1010, 1, le(kSaveSignature, 4)), SdoAbort::none);
  EXPECT_EQ(u32(0x2100, 9), crc);
  EXPECT_EQ(u32(0x2100, 2), 0U);
  power_cycle();
  EXPECT_EQ(boot_.source, phalanx::firmware::BootSource::slot_a);
  EXPECT_EQ(u32(0x2100, 4), crc);
  EXPECT_EQ(u32(0x2100, 9), crc);
  EXPECT_EQ(upload(*od_, entry("safety.temperature_max").index, entry("safety.temperature_max").sub), f32(70.0F));
  EXPECT_EQ(sim_.app().active_parameters().safety.temperature_max, 70.0F);
}

TEST_F(Dictionary, StoreCutByPowerLossReportsTheFlashErrorAndKeepsTheStoredCrc) {
  ASSERT_EQ(set("safety.temperature_max", 70.0F), SdoAbort::none);
  ASSERT_EQ(download(*od_, 0x2100, 1, Bytes{1}), SdoAbort::none);
  sim_.flash().arm_power_cut(1);
  EXPECT_EQ(download(*od_, 0x1010, 1, le(kSaveSignature, 4)), SdoAbort::hardware_error);
  EXPECT_EQ(u32(0x2100, 2), 0x84U);  // 0x80 | flash_error
  EXPECT_EQ(upload_string(*od_, 0x2100, 3), "store: flash_error");
  EXPECT_EQ(u32(0x2100, 9), 0U);
  power_cycle();
  EXPECT_EQ(boot_.source, phalanx::firmware::BootSource::defaults);  // the old set (none): never a mix
}

TEST_F(Dictionary, RestoreMakesTheDefaultsStagingCommittedAndStored) {
  ASSERT_EQ(set("safety.temperature_max", 70.0F), SdoAbort::none);
  ASSERT_EQ(download(*od_, 0x2100, 1, Bytes{1}), SdoAbort::none);
  ASSERT_EQ(download(*od_, 0x1010, 1, le(kSaveSignature, 4)), SdoAbort::none);
  ASSERT_EQ(set("safety.temperature_max", 60.0F), SdoAbort::none);  // staging edit, dropped by restore
  EXPECT_EQ(download(*od_, 0x1011, 1, le(kSaveSignature, 4)), SdoAbort::cannot_store);  // wrong signature
  EXPECT_EQ(download(*od_, 0x1011, 1, le(kLoadSignature, 4)), SdoAbort::none);
  const std::uint32_t def = crc_of(FirmwareParams{});
  EXPECT_EQ(u32(0x2100, 4), def);
  EXPECT_EQ(u32(0x2100, 6), def);
  EXPECT_EQ(u32(0x2100, 9), def);
  EXPECT_EQ(u32(0x2100, 5), 1U);
  sim_.cycle();
  EXPECT_EQ(sim_.app().active_parameters().safety.temperature_max, FirmwareParams{}.safety.temperature_max);
  power_cycle();
  EXPECT_EQ(u32(0x2100, 4), def);
  EXPECT_EQ(u32(0x2100, 9), def);
}

TEST_F(Dictionary, CommandObjects) {
  EXPECT_EQ(download(*od_, 0x2202, 0, Bytes{0x80}), SdoAbort::device_state);  // clear fault, not faulted
  EXPECT_EQ(u32(0x2203, 0), 7U);                                              // not_faulted
  EXPECT_EQ(download(*od_, 0x2202, 0, Bytes{0x55}), SdoAbort::invalid_value);
  EXPECT_EQ(u32(0x2203, 0), 1U);                                      // unknown_command
  EXPECT_EQ(download(*od_, 0x2202, 0, Bytes{0x02}), SdoAbort::none);  // run
  EXPECT_EQ(u32(0x2203, 0), 0U);
  EXPECT_EQ(u32(0x2202, 0), 2U);
  sim_.set_keepalive(1);
  sim_.run(2);
  EXPECT_EQ(sim_.app().mode(), Mode::run);
  // a reference through 0x2201: each write submits the whole object
  EXPECT_EQ(download(*od_, 0x2201, 1, le(5000, 2)), SdoAbort::none);  // 0.5 rad dist
  // A step command is ramped at limits.velocity_max (finger_app.hpp, "Reference
  // shaping"): 0.15 rad from the start pose in 25 cycles, then exactly the command.
  sim_.run(30);
  EXPECT_NEAR(sim_.app().reference().theta(0), 0.5F, 1e-6F);
  EXPECT_EQ(u32(0x2201, 1), 5000U);
  EXPECT_EQ(download(*od_, 0x2201, 3, le(static_cast<std::uint16_t>(-30000), 2)), SdoAbort::device_state);
  EXPECT_EQ(u32(0x2203, 0), 11U);                                             // reference_out_of_range
  EXPECT_EQ(u32(0x2201, 3), 0U);                                              // unchanged
  EXPECT_EQ(download(*od_, 0x2202, 0, Bytes{0x13}), SdoAbort::device_state);  // identify from run
  EXPECT_EQ(u32(0x2203, 0), 5U);                                              // transition_not_allowed
}

TEST_F(Dictionary, TelemetryObjects) {
  sim_.run(5);
  const auto& t = sim_.app().telemetry();
  EXPECT_EQ(u32(0x2200, 0), 15U);
  EXPECT_EQ(u32(0x2200, 1), static_cast<std::uint16_t>(pdo::to_raw(t.m.q(0), pdo::kAngleLsb)));
  EXPECT_EQ(u32(0x2200, 3), static_cast<std::uint16_t>(pdo::to_raw(t.m.q(2), pdo::kAngleLsb)));
  EXPECT_EQ(u32(0x2200, 10), static_cast<std::uint32_t>(Mode::idle));
  EXPECT_EQ(u32(0x2200, 11), 0U);
  EXPECT_EQ(u32(0x2200, 12), 0U);
  // Motor temperatures (on no PDO; 0.1 degC): the simulated motors sit near ambient (25 degC).
  for (int m = 0; m < 3; ++m) {
    const auto raw = static_cast<std::int16_t>(u32(0x2200, static_cast<std::uint8_t>(13 + m)));
    EXPECT_EQ(raw, pdo::to_raw(static_cast<float>(sim_.app().telemetry().temperature(m)), pdo::kTemperatureLsb));
    EXPECT_NEAR(static_cast<double>(raw) * 0.1, 25.0, 5.0) << "motor " << m + 1;
  }
  SdoAbort a = SdoAbort::none;
  (void)upload(*od_, 0x2200, 16, &a);
  EXPECT_EQ(a, SdoAbort::no_sub_index);
}

TEST_F(Dictionary, CanControllerCounters) {
  EXPECT_EQ(u32(0x2204, 0), 5U);
  EXPECT_EQ(u32(0x2204, 1), 0U);
  comm_->can_counters = {.tec = 17, .rec = 130, .bus_off_events = 2, .rx_overruns = 40000, .tx_errors = 7};
  EXPECT_EQ(u32(0x2204, 1), 17U);
  EXPECT_EQ(u32(0x2204, 2), 130U);
  EXPECT_EQ(u32(0x2204, 3), 2U);
  EXPECT_EQ(u32(0x2204, 4), 40000U);
  EXPECT_EQ(u32(0x2204, 5), 7U);
  SdoAbort a = SdoAbort::none;
  (void)upload(*od_, 0x2204, 6, &a);
  EXPECT_EQ(a, SdoAbort::no_sub_index);
  EXPECT_EQ(download(*od_, 0x2204, 1, Bytes{0}), SdoAbort::read_only);
}

TEST_F(Dictionary, IdentificationLogLayout) {
  Bytes log = upload(*od_, 0x2103, 0);
  ASSERT_EQ(log.size(), kIdLogHeaderSize);  // no samples yet
  EXPECT_EQ(log[0], kIdLogLayoutVersion);
  EXPECT_EQ(log[3], phalanx::firmware::kIdLogRuns);
  sim_.set_keepalive(1);
  ASSERT_EQ(download(*od_, 0x2202, 0, Bytes{0x13}), SdoAbort::none);  // identify motor 1
  sim_.run(5);
  ASSERT_EQ(sim_.app().mode(), Mode::identify);
  SdoAbort a = SdoAbort::none;
  (void)upload(*od_, 0x2103, 0, &a);
  EXPECT_EQ(a, SdoAbort::device_state);
  sim_.run_until([&] { return sim_.app().mode() != Mode::identify; }, 200'000);
  log = upload(*od_, 0x2103, 0);
  const auto& l = sim_.app().identification_log();
  ASSERT_EQ(log.size(), kIdLogHeaderSize + 4U * l.size());
  EXPECT_EQ(log[2], 1U);  // motor
  EXPECT_EQ(log[6] | (log[7] << 8), static_cast<int>(l.samples_per_run()));
  EXPECT_EQ(log[8] | (log[9] << 8), static_cast<int>(l.size()));
  if (l.size() > 0) {
    EXPECT_EQ(static_cast<std::int16_t>(log[kIdLogHeaderSize] | (log[kIdLogHeaderSize + 1] << 8)), l.raw(0).velocity);
    EXPECT_EQ(static_cast<std::int16_t>(log[kIdLogHeaderSize + 2] | (log[kIdLogHeaderSize + 3] << 8)), l.raw(0).duty);
  }
}

}  // namespace

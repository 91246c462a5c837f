#pragma once
// STM32G4 FDCAN register block (RM0440 rev 8, section 44.4 "FDCAN registers").
// Only the registers the driver uses are named; the rest are padding.
// The block is an overlay: the board points it at 0x4000'6400 (FDCAN1); host
// tests point it at a zero-initialised instance in RAM.
#include <cstddef>
#include <cstdint>

namespace phalanx::drivers::fdcan {

struct FdcanRegisters {
  volatile std::uint32_t CREL;    // 0x00 core release
  volatile std::uint32_t ENDN;    // 0x04 endian
  std::uint32_t reserved0;        // 0x08
  volatile std::uint32_t DBTP;    // 0x0C data bit timing and prescaler
  volatile std::uint32_t TEST;    // 0x10
  volatile std::uint32_t RWD;     // 0x14 RAM watchdog
  volatile std::uint32_t CCCR;    // 0x18 CC control
  volatile std::uint32_t NBTP;    // 0x1C nominal bit timing and prescaler
  volatile std::uint32_t TSCC;    // 0x20 timestamp counter configuration
  volatile std::uint32_t TSCV;    // 0x24 timestamp counter value
  volatile std::uint32_t TOCC;    // 0x28 timeout counter configuration
  volatile std::uint32_t TOCV;    // 0x2C
  std::uint32_t reserved1[4];     // 0x30..0x3C
  volatile std::uint32_t ECR;     // 0x40 error counter
  volatile std::uint32_t PSR;     // 0x44 protocol status
  volatile std::uint32_t TDCR;    // 0x48 transmitter delay compensation
  std::uint32_t reserved2;        // 0x4C
  volatile std::uint32_t IR;      // 0x50 interrupt (write 1 to clear)
  volatile std::uint32_t IE;      // 0x54 interrupt enable
  volatile std::uint32_t ILS;     // 0x58 interrupt line select
  volatile std::uint32_t ILE;     // 0x5C interrupt line enable
  std::uint32_t reserved3[8];     // 0x60..0x7C
  volatile std::uint32_t RXGFC;   // 0x80 global filter configuration
  volatile std::uint32_t XIDAM;   // 0x84 extended ID AND mask
  volatile std::uint32_t HPMS;    // 0x88 high-priority message status
  std::uint32_t reserved4;        // 0x8C
  volatile std::uint32_t RXF0S;   // 0x90 Rx FIFO 0 status
  volatile std::uint32_t RXF0A;   // 0x94 Rx FIFO 0 acknowledge
  volatile std::uint32_t RXF1S;   // 0x98
  volatile std::uint32_t RXF1A;   // 0x9C
  std::uint32_t reserved5[8];     // 0xA0..0xBC
  volatile std::uint32_t TXBC;    // 0xC0 Tx buffer configuration
  volatile std::uint32_t TXFQS;   // 0xC4 Tx FIFO/queue status
  volatile std::uint32_t TXBRP;   // 0xC8 Tx buffer request pending
  volatile std::uint32_t TXBAR;   // 0xCC Tx buffer add request
  volatile std::uint32_t TXBCR;   // 0xD0 Tx buffer cancellation request
  volatile std::uint32_t TXBTO;   // 0xD4 Tx buffer transmission occurred
  volatile std::uint32_t TXBCF;   // 0xD8 Tx buffer cancellation finished
  volatile std::uint32_t TXBTIE;  // 0xDC
  volatile std::uint32_t TXBCIE;  // 0xE0
  volatile std::uint32_t TXEFS;   // 0xE4 Tx event FIFO status
  volatile std::uint32_t TXEFA;   // 0xE8 Tx event FIFO acknowledge
};

static_assert(offsetof(FdcanRegisters, DBTP) == 0x0C);
static_assert(offsetof(FdcanRegisters, CCCR) == 0x18);
static_assert(offsetof(FdcanRegisters, NBTP) == 0x1C);
static_assert(offsetof(FdcanRegisters, ECR) == 0x40);
static_assert(offsetof(FdcanRegisters, TDCR) == 0x48);
static_assert(offsetof(FdcanRegisters, IR) == 0x50);
static_assert(offsetof(FdcanRegisters, RXGFC) == 0x80);
static_assert(offsetof(FdcanRegisters, RXF0S) == 0x90);
static_assert(offsetof(FdcanRegisters, TXBC) == 0xC0);
static_assert(offsetof(FdcanRegisters, TXEFA) == 0xE8);

inline constexpr std::uintptr_t kFdcan1Base = 0x4000'6400u;
inline constexpr std::uintptr_t kSramCanBase = 0x4000'A400u;  // message RAM of FDCAN1

namespace cccr {
inline constexpr std::uint32_t INIT = 1u << 0;
inline constexpr std::uint32_t CCE = 1u << 1;  // configuration change enable
inline constexpr std::uint32_t ASM = 1u << 2;  // restricted operation
inline constexpr std::uint32_t CSA = 1u << 3;
inline constexpr std::uint32_t CSR = 1u << 4;
inline constexpr std::uint32_t MON = 1u << 5;  // bus monitoring
inline constexpr std::uint32_t DAR = 1u << 6;  // disable automatic retransmission
inline constexpr std::uint32_t TEST = 1u << 7;
inline constexpr std::uint32_t FDOE = 1u << 8;   // FD operation enable
inline constexpr std::uint32_t BRSE = 1u << 9;   // bit-rate switching enable
inline constexpr std::uint32_t PXHD = 1u << 12;  // protocol exception handling disable
inline constexpr std::uint32_t EFBI = 1u << 13;
inline constexpr std::uint32_t TXP = 1u << 14;
inline constexpr std::uint32_t NISO = 1u << 15;  // 1: Bosch non-ISO FD; we keep 0 (ISO 11898-1:2015)
}  // namespace cccr

namespace nbtp {                           // fields hold value - 1
inline constexpr unsigned NTSEG2_Pos = 0;  // 7 bits
inline constexpr unsigned NTSEG1_Pos = 8;  // 8 bits
inline constexpr unsigned NBRP_Pos = 16;   // 9 bits
inline constexpr unsigned NSJW_Pos = 25;   // 7 bits
inline constexpr std::uint32_t NTSEG2_Msk = 0x7Fu << NTSEG2_Pos;
inline constexpr std::uint32_t NTSEG1_Msk = 0xFFu << NTSEG1_Pos;
inline constexpr std::uint32_t NBRP_Msk = 0x1FFu << NBRP_Pos;
inline constexpr std::uint32_t NSJW_Msk = 0x7Fu << NSJW_Pos;
}  // namespace nbtp

namespace dbtp {                           // fields hold value - 1
inline constexpr unsigned DSJW_Pos = 0;    // 4 bits
inline constexpr unsigned DTSEG2_Pos = 4;  // 4 bits
inline constexpr unsigned DTSEG1_Pos = 8;  // 5 bits
inline constexpr unsigned DBRP_Pos = 16;   // 5 bits
inline constexpr std::uint32_t DSJW_Msk = 0xFu << DSJW_Pos;
inline constexpr std::uint32_t DTSEG2_Msk = 0xFu << DTSEG2_Pos;
inline constexpr std::uint32_t DTSEG1_Msk = 0x1Fu << DTSEG1_Pos;
inline constexpr std::uint32_t DBRP_Msk = 0x1Fu << DBRP_Pos;
inline constexpr std::uint32_t TDC = 1u << 23;  // transceiver delay compensation enable
}  // namespace dbtp

namespace tdcr {
inline constexpr unsigned TDCF_Pos = 0;  // 7 bits, filter window
inline constexpr unsigned TDCO_Pos = 8;  // 7 bits, offset (mtq)
inline constexpr std::uint32_t TDCF_Msk = 0x7Fu << TDCF_Pos;
inline constexpr std::uint32_t TDCO_Msk = 0x7Fu << TDCO_Pos;
}  // namespace tdcr

namespace ecr {
inline constexpr std::uint32_t TEC_Msk = 0xFFu;  // bits 7:0
inline constexpr unsigned REC_Pos = 8;           // bits 14:8
inline constexpr std::uint32_t REC_Msk = 0x7Fu << REC_Pos;
inline constexpr std::uint32_t RP = 1u << 15;  // receive error passive
inline constexpr unsigned CEL_Pos = 16;        // CAN error logging, bits 23:16
inline constexpr std::uint32_t CEL_Msk = 0xFFu << CEL_Pos;
}  // namespace ecr

namespace psr {
inline constexpr std::uint32_t LEC_Msk = 0x7u;  // last error code
inline constexpr std::uint32_t EP = 1u << 5;    // error passive
inline constexpr std::uint32_t EW = 1u << 6;    // warning
inline constexpr std::uint32_t BO = 1u << 7;    // bus-off
}  // namespace psr

namespace ir {  // G4 bit positions (differ from the generic M_CAN!)
inline constexpr std::uint32_t RF0N = 1u << 0;
inline constexpr std::uint32_t RF0F = 1u << 1;
inline constexpr std::uint32_t RF0L = 1u << 2;  // Rx FIFO 0 message lost
inline constexpr std::uint32_t RF1N = 1u << 3;
inline constexpr std::uint32_t RF1F = 1u << 4;
inline constexpr std::uint32_t RF1L = 1u << 5;
inline constexpr std::uint32_t TC = 1u << 7;
inline constexpr std::uint32_t TEFL = 1u << 12;
inline constexpr std::uint32_t EP = 1u << 17;
inline constexpr std::uint32_t EW = 1u << 18;
inline constexpr std::uint32_t BO = 1u << 19;  // bus-off status changed
inline constexpr std::uint32_t PEA = 1u << 21;
inline constexpr std::uint32_t PED = 1u << 22;
inline constexpr std::uint32_t ALL = 0x00FF'FFFFu;
}  // namespace ir

namespace ils {  // G4 interrupt groups -> line 0/1
inline constexpr std::uint32_t RXFIFO0 = 1u << 0;
inline constexpr std::uint32_t RXFIFO1 = 1u << 1;
inline constexpr std::uint32_t SMSG = 1u << 2;
inline constexpr std::uint32_t TFERR = 1u << 3;
inline constexpr std::uint32_t MISC = 1u << 4;
inline constexpr std::uint32_t BERR = 1u << 5;
inline constexpr std::uint32_t PERR = 1u << 6;
}  // namespace ils

namespace ile {
inline constexpr std::uint32_t EINT0 = 1u << 0;
inline constexpr std::uint32_t EINT1 = 1u << 1;
}  // namespace ile

namespace rxgfc {
inline constexpr std::uint32_t RRFE = 1u << 0;  // reject remote frames, extended
inline constexpr std::uint32_t RRFS = 1u << 1;  // reject remote frames, standard
inline constexpr unsigned ANFE_Pos = 2;         // non-matching extended: 0 FIFO0, 1 FIFO1, 2/3 reject
inline constexpr unsigned ANFS_Pos = 4;         // non-matching standard
inline constexpr std::uint32_t ANFE_Msk = 0x3u << ANFE_Pos;
inline constexpr std::uint32_t ANFS_Msk = 0x3u << ANFS_Pos;
inline constexpr std::uint32_t F1OM = 1u << 8;  // FIFO1 overwrite mode
inline constexpr std::uint32_t F0OM = 1u << 9;  // FIFO0 overwrite mode
inline constexpr unsigned LSS_Pos = 16;         // number of standard filters (0..28)
inline constexpr std::uint32_t LSS_Msk = 0x1Fu << LSS_Pos;
inline constexpr unsigned LSE_Pos = 24;  // number of extended filters (0..8)
inline constexpr std::uint32_t LSE_Msk = 0xFu << LSE_Pos;
}  // namespace rxgfc

namespace rxfs {                                // RXF0S / RXF1S
inline constexpr std::uint32_t FFL_Msk = 0xFu;  // fill level (0..3)
inline constexpr unsigned FGI_Pos = 8;          // get index
inline constexpr std::uint32_t FGI_Msk = 0x3u << FGI_Pos;
inline constexpr unsigned FPI_Pos = 16;  // put index
inline constexpr std::uint32_t FPI_Msk = 0x3u << FPI_Pos;
inline constexpr std::uint32_t FF = 1u << 24;   // full
inline constexpr std::uint32_t RFL = 1u << 25;  // message lost
}  // namespace rxfs

namespace txbc {
inline constexpr std::uint32_t TFQM = 1u << 24;  // 0: FIFO (order of requests), 1: queue (by id)
}

namespace txfqs {
inline constexpr std::uint32_t TFFL_Msk = 0x7u;  // free level
inline constexpr unsigned TFGI_Pos = 8;
inline constexpr std::uint32_t TFGI_Msk = 0x3u << TFGI_Pos;
inline constexpr unsigned TFQPI_Pos = 16;  // put index
inline constexpr std::uint32_t TFQPI_Msk = 0x3u << TFQPI_Pos;
inline constexpr std::uint32_t TFQF = 1u << 21;  // FIFO/queue full
}  // namespace txfqs

namespace tscc {
inline constexpr std::uint32_t TSS_Internal = 1u << 0;  // TSS = 01: counter in bit times (x TCP+1)
}

}  // namespace phalanx::drivers::fdcan

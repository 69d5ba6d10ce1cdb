#include "replay/chunk_ledger.h"

#include <gtest/gtest.h>

namespace camrl::replay {
namespace {

TEST(ChunkLedgerTest, CountsEachFateAndGapsAsLost) {
  ChunkLedger l;
  l.Account(3, 0, ChunkFate::kStored);
  l.Account(3, 1, ChunkFate::kRejected);
  l.Account(3, 4, ChunkFate::kStored);  // 2 and 3 never arrived
  l.Account(3, 5, ChunkFate::kDiscarded);
  ASSERT_EQ(l.actors().at(3).size(), 1u);
  const IncarnationLedger& a = l.actors().at(3)[0];
  EXPECT_EQ(a.numbered, 6u);
  EXPECT_EQ(a.stored, 2u);
  EXPECT_EQ(a.rejected, 1u);
  EXPECT_EQ(a.discarded, 1u);
  EXPECT_EQ(a.lost, 2u);
  EXPECT_EQ(a.numbered, a.stored + a.rejected + a.discarded + a.lost);
}

TEST(ChunkLedgerTest, ASequenceRestartIsANewIncarnationOfTheActor) {
  ChunkLedger l;
  for (int i = 0; i < 5; ++i) l.Account(1, i, ChunkFate::kStored);
  l.Account(1, 0, ChunkFate::kStored);  // the actor was restarted
  l.Account(1, 1, ChunkFate::kStored);
  ASSERT_EQ(l.actors().at(1).size(), 2u);
  EXPECT_EQ(l.actors().at(1)[0].numbered, 5u);
  EXPECT_EQ(l.actors().at(1)[1].numbered, 2u);
  EXPECT_EQ(l.actors().at(1)[1].lost, 0u);
  EXPECT_EQ(l.Totals().stored, 7u);
}

TEST(ChunkLedgerTest, SerializeParseRoundTripKeepsEverythingAndRestores) {
  ChunkLedger l;
  l.Account(0, 0, ChunkFate::kStored);
  l.Account(0, 3, ChunkFate::kRejected);
  l.Account(7, 0, ChunkFate::kDiscarded);
  l.CountRestore();
  StatusOr<ChunkLedger> p = ChunkLedger::Parse(l.Serialize());
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_EQ(p->Serialize(), l.Serialize());
  EXPECT_EQ(p->restores(), 1u);
  EXPECT_EQ(p->actors().at(0)[0].lost, 2u);
  // Continuing after a restore: the numbers the dead replay took are gaps, counted lost.
  p->Account(0, 9, ChunkFate::kStored);
  EXPECT_EQ(p->actors().at(0)[0].lost, 2u + 5u);
}

TEST(ChunkLedgerTest, ParseRefusesInconsistentLines) {
  EXPECT_FALSE(ChunkLedger::Parse("camrl-ledger 1 restores 0\n1 5 1 1 1 1\n").ok());  // 5 != 4
  EXPECT_FALSE(ChunkLedger::Parse("nonsense\n").ok());
  EXPECT_FALSE(ChunkLedger::Parse("camrl-ledger 1 restores 0\n1 2 x\n").ok());
  EXPECT_TRUE(ChunkLedger::Parse("camrl-ledger 1 restores 2\n1 4 1 1 1 1\n").ok());
}

TEST(ChunkLedgerTest, JsonNamesEveryActorAndField) {
  ChunkLedger l;
  l.Account(2, 1, ChunkFate::kStored);
  const std::string j = l.ToJson();
  EXPECT_NE(j.find("\"2\": [{\"numbered\": 2, \"stored\": 1, \"rejected\": 0, \"discarded\": 0, \"lost\": 1}]"),
            std::string::npos) << j;
}

}  // namespace
}  // namespace camrl::replay

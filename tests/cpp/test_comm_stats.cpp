// The communication counters of fix pore/network (src_fix/comm_stats.h) on call sequences
// of CommBrick::forward_comm(Fix *) / reverse_comm(Fix *): per swap one pack into the send
// buffer, then one unpack from the receive buffer (a swap with another rank) or from the send
// buffer itself (a swap with itself).

#include "comm_stats.h"

#include <gtest/gtest.h>

using namespace LAMMPS_NS::CommStats;

namespace {

// one swap as CommBrick makes it: `send` atoms packed at `width` values each, `recv` atoms
// unpacked, with another rank (remote) or with itself
void swap(Counter &c, double *send_buf, double *recv_buf, bool remote, int send, int recv,
          int width)
{
  c.packed(send_buf, send, send * width);
  c.unpacked(remote ? recv_buf : send_buf, recv);
}

}    // namespace

TEST(CommStats, ForwardCommOfTwoRanksInX)
{
  // a 2 x 1 grid, box non-periodic in x, periodic in y: swaps x-left (remote, nothing to
  // send from the left rank), x-right (remote), y-down and y-up (self: periodic copies)
  double send_buf[1], recv_buf[1];
  Counter c;
  c.on = true;
  c.site = SOLVE;
  const int width = 3;    // one vector, 3 slots per atom
  c.begin(true, width);
  swap(c, send_buf, recv_buf, true, 0, 12, width);
  swap(c, send_buf, recv_buf, true, 12, 0, width);
  swap(c, send_buf, recv_buf, false, 5, 5, width);
  swap(c, send_buf, recv_buf, false, 7, 7, width);
  const Tally &t = c.tally[SOLVE];
  EXPECT_EQ(t.forward, 1);
  EXPECT_EQ(t.reverse, 0);
  EXPECT_EQ(t.swaps, 4);
  EXPECT_EQ(t.remote, 2);
  EXPECT_EQ(t.messages, 1);    // the left swap sent nothing: no message
  EXPECT_EQ(t.values, 12 * width);
  EXPECT_EQ(t.fwd_atoms, 12);
  EXPECT_EQ(t.rev_atoms, 0);
  EXPECT_EQ(t.recv_messages, 1);
  EXPECT_EQ(t.recv_values, 12 * width);
  for (int s = 0; s < NSITE; s++)
    if (s != SOLVE) EXPECT_EQ(c.tally[s].swaps, 0) << SITE_NAMES[s];
}

TEST(CommStats, ReverseCommCountsWhatItPacksAndSites)
{
  double send_buf[1], recv_buf[1];
  Counter c;
  c.on = true;
  c.site = FORCES;
  c.begin(false, 5);
  // reverse: the pack holds the ghosts received in that swap, the unpack the atoms sent
  swap(c, send_buf, recv_buf, true, 9, 4, 5);
  swap(c, send_buf, recv_buf, true, 3, 8, 5);
  c.collective(3 * 8);
  c.site = PREDICTOR;
  c.begin(false, 2);
  swap(c, send_buf, recv_buf, true, 9, 4, 2);
  c.migrate(40);
  c.migrate(40);
  const Tally &f = c.tally[FORCES], &p = c.tally[PREDICTOR], &m = c.tally[MIGRATE];
  EXPECT_EQ(f.reverse, 1);
  EXPECT_EQ(f.messages, 2);
  EXPECT_EQ(f.values, (9 + 3) * 5);
  EXPECT_EQ(f.rev_atoms, 12);
  EXPECT_EQ(f.fwd_atoms, 0);
  EXPECT_EQ(f.recv_values, (4 + 8) * 5);
  EXPECT_EQ(f.collectives, 1);
  EXPECT_EQ(f.coll_bytes, 24);
  EXPECT_EQ(p.messages, 1);
  EXPECT_EQ(p.values, 18);
  EXPECT_EQ(p.recv_values, 8);
  EXPECT_EQ(m.migrated, 2);
  EXPECT_EQ(m.migrate_values, 80);

  // the flat form carries every field, and reset clears them
  long flat[NSITE * NFIELD];
  c.flatten(flat);
  const Tally back = Counter::unflatten(&flat[FORCES * NFIELD]);
  EXPECT_EQ(back.forward, f.forward);
  EXPECT_EQ(back.reverse, f.reverse);
  EXPECT_EQ(back.swaps, f.swaps);
  EXPECT_EQ(back.remote, f.remote);
  EXPECT_EQ(back.messages, f.messages);
  EXPECT_EQ(back.values, f.values);
  EXPECT_EQ(back.fwd_atoms, f.fwd_atoms);
  EXPECT_EQ(back.rev_atoms, f.rev_atoms);
  EXPECT_EQ(back.recv_messages, f.recv_messages);
  EXPECT_EQ(back.recv_values, f.recv_values);
  EXPECT_EQ(back.collectives, f.collectives);
  EXPECT_EQ(back.coll_bytes, f.coll_bytes);
  EXPECT_EQ(Counter::unflatten(&flat[MIGRATE * NFIELD]).migrate_values, 80);
  c.reset();
  EXPECT_EQ(c.tally[FORCES].values, 0);
  EXPECT_EQ(c.tally[MIGRATE].migrated, 0);
}

TEST(CommStats, OneRankSendsNothing)
{
  // every swap of a single rank is with itself (periodic images) or empty
  double send_buf[1], recv_buf[1];
  Counter c;
  c.on = true;
  c.begin(true, 2);
  swap(c, send_buf, recv_buf, false, 30, 30, 2);
  swap(c, send_buf, recv_buf, false, 0, 0, 2);
  EXPECT_EQ(c.tally[SOLVE].swaps, 2);
  EXPECT_EQ(c.tally[SOLVE].remote, 0);
  EXPECT_EQ(c.tally[SOLVE].messages, 0);
  EXPECT_EQ(c.tally[SOLVE].values, 0);
}

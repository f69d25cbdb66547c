"""EventOrder: a sweep's lines in the order things happened, whatever order they arrive in."""

from ltlrl.experiments.events import Board, Event, EventOrder


class Clock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def ordered(hold: float = 1.0):
    clock, out = Clock(), []
    order = EventOrder(lambda e: out.append(f"{e.kind} {e.name} {e.frames}"), out.append,
                       hold=hold, clock=clock)
    return order, clock, out


def test_a_start_that_arrives_before_the_end_that_freed_its_core_is_shown_after_it():
    order, clock, out = ordered()
    order.add(Event("start", "A", 0, 1.0))
    order.add(Event("start", "B", 0, 5.2))      # B got A's core; its start reached us first
    clock.now = 0.6
    order.flush()
    assert out == []                            # both still within the hold
    order.add(Event("end", "A", 100, 5.0))      # A's end, posted before B's start
    clock.now = 1.7
    order.flush()
    assert out == ["start A 0"]                 # A's end waits for the driver's result line
    order.finished("A", "done A")
    order.flush()
    assert out == ["start A 0", "done A", "start B 0"]


def test_an_end_waits_for_its_result_and_holds_back_everything_after_it():
    order, clock, out = ordered(hold=0.0)
    order.add(Event("end", "A", 100, 1.0))
    order.add(Event("frames", "B", 50, 2.0))
    order.flush()
    assert out == []
    order.finished("A", "FAILED A: boom")
    order.flush()
    assert out == ["FAILED A: boom", "frames B 50"]


def test_a_result_without_an_end_is_shown_after_the_hold_and_a_late_end_is_not_repeated():
    order, clock, out = ordered()
    order.finished("A", "FAILED A: worker died")  # its worker died before posting an end
    order.flush()
    assert out == []
    clock.now = 1.0
    order.flush()
    assert out == ["FAILED A: worker died"]
    order.add(Event("end", "A", 0, 0.5))
    clock.now = 3.0
    order.flush(final=True)
    assert out == ["FAILED A: worker died"]


def test_a_late_end_takes_the_place_of_the_stand_in_once():
    order, clock, out = ordered()
    order.finished("A", "done A")               # the result came before its end event
    order.add(Event("end", "A", 100, 0.0))
    order.add(Event("start", "B", 0, 1e12))
    clock.now = 2.0
    order.flush()
    assert out == ["done A", "start B 0"]


def test_the_final_flush_shows_what_is_held_and_drops_ends_without_results():
    order, clock, out = ordered()
    order.add(Event("start", "A", 0, 1.0))
    order.add(Event("end", "A", 10, 2.0))       # the sweep was interrupted before A's result
    order.add(Event("start", "B", 0, 3.0))
    order.flush(final=True)
    assert out == ["start A 0", "start B 0"]


def test_a_board_with_a_listener_forwards_and_without_one_collects():
    seen = []
    Board(seen.append).post(Event.now("start", "A", 0))
    assert [e.name for e in seen] == ["A"]
    board = Board()
    board.post(Event("frames", "A", 5, 1.0))
    assert board.drain() == [Event("frames", "A", 5, 1.0)] and board.drain() == []

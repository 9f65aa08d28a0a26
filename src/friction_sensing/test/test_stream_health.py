"""StreamHealth: a report states the faults since the previous one, then returns to OK."""

from friction_sensing.stream_health import StreamHealth


def test_a_gap_and_unusable_samples_warn_once_then_the_report_is_ok():
    health = StreamHealth(silent_after_s=0.5)
    assert health.report(0.0).message == 'no input yet'
    health.add(0.1, 0, 10)
    health.add(0.2, 30, 10, unusable=4)  # 20 samples lost
    report = health.report(0.3)
    assert not report.ok
    assert report.message == '1 sequence gap(s), 20 sample(s) lost; 4 of 20 samples unusable'
    health.add(0.4, 40, 10)
    report = health.report(0.5)
    assert report.ok and report.message == 'processing'
    assert report.values['sequence_gaps'] == 1 and report.values['lost_samples'] == 20


def test_silence_warns_until_input_arrives_again():
    health = StreamHealth(silent_after_s=0.5)
    health.add(1.0, 0, 10)
    assert health.report(1.4).ok
    report = health.report(2.0)
    assert not report.ok and report.message == 'no input for 1.0 s'
    health.add(2.1, 10, 10)
    assert health.report(2.2).ok


def test_a_restarted_stage_expects_no_particular_sequence():
    health = StreamHealth(silent_after_s=0.5)
    health.add(0.0, 100, 10)
    health.restart()
    health.add(0.1, 0, 10)
    assert health.report(0.2).ok

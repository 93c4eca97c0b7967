"""`hopsim sweep --format parquet` read by pyarrow (an independent Parquet reader): the same
values as the CSV of the same sweep, in typed columns."""

import math

# Installed by scripts/python-tests.sh: an import error is a failure, not a skip.
import pyarrow as pa
import pyarrow.parquet as pq
from conftest import SCENARIOS, read_csv

SCENARIO = SCENARIOS / "seyfarth2002.toml"


def test_parquet_holds_the_csv_values(cli, tmp_path):
    args = ["sweep", SCENARIO, "--axis", "leg.K=20:30:4", "--axis", "leg.alpha0_deg=0:70:3",
            "--axis", "start.apex_speed_m_s=4:5:2", "--criterion", "both", "--steps", "10",
            "--quiet", "--out", tmp_path]
    cli(*args)
    cli(*args, "--format", "parquet")
    csv = read_csv(tmp_path / "seyfarth2002" / "sweep_numerical.csv")
    table = pq.read_table(tmp_path / "seyfarth2002" / "sweep_numerical.parquet")
    assert table.column_names == list(csv.keys())
    assert table.num_rows == len(csv["leg.K"]) == 24
    types = {name: table.schema.field(name).type for name in table.column_names}
    assert types["leg.K"] == pa.float64()
    assert types["steps"] == pa.int64()
    assert types["survived"] == pa.bool_()
    assert types["failure"] == pa.string()
    assert types["reason"] == pa.string()
    for name in table.column_names:
        values = table.column(name).to_pylist()
        for got, text in zip(values, csv[name]):
            if text == "":
                assert got is None, (name, got)
            elif types[name] == pa.float64():
                assert got == float(text) and not math.isnan(got), (name, got, text)
            elif types[name] == pa.int64():
                assert got == int(text), (name, got, text)
            elif types[name] == pa.bool_():
                assert got == (text == "true"), (name, got, text)
            else:
                assert got == text, (name, got, text)
    # The invalid cells (alpha0 = 0) carry their reason and no values.
    reasons = [r for r in table.column("reason").to_pylist() if r]
    assert len(reasons) == 8 and all(r.startswith("leg.alpha0_deg: expected") for r in reasons)

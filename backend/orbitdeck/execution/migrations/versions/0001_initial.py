"""The job store as it was before migrations: jobs, share links, sweeps.

Revision ID: 0001
Revises:
"""

import sqlalchemy as sa
from alembic import op

revision = "0001"
down_revision = None
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table(
        "jobs",
        sa.Column("id", sa.String(32), primary_key=True),
        sa.Column("kind", sa.String(32), nullable=False),
        sa.Column("name", sa.String(200), nullable=True),
        sa.Column("spec_json", sa.Text, nullable=False),
        sa.Column("spec_hash", sa.String(64), nullable=False),
        sa.Column("status", sa.String(16), nullable=False),
        sa.Column("progress", sa.Float, nullable=False),
        sa.Column("message", sa.Text, nullable=False),
        sa.Column("created_at", sa.DateTime, nullable=False),
        sa.Column("started_at", sa.DateTime, nullable=True),
        sa.Column("finished_at", sa.DateTime, nullable=True),
        sa.Column("error_msg", sa.Text, nullable=True),
        sa.Column("error_diagnostic", sa.Text, nullable=True),
        sa.Column("result_key", sa.String(32), nullable=True),
        sa.Column("result_status", sa.Text, nullable=True),
        sa.Column("summary_json", sa.Text, nullable=True),
        sa.Column("attempts", sa.Integer, nullable=False),
        sa.Column("cancel_requested", sa.Boolean, nullable=False),
        sa.Column("cached_from", sa.String(32), nullable=True),
        sa.Column("sweep_id", sa.String(32), nullable=True),
    )
    for column in ("spec_hash", "sweep_id", "created_at", "status"):
        op.create_index(f"ix_jobs_{column}", "jobs", [column])
    op.create_table(
        "shares",
        sa.Column("token_sha256", sa.String(64), primary_key=True),
        sa.Column("job_id", sa.String(32), nullable=False),
        sa.Column("created_at", sa.DateTime, nullable=False),
    )
    op.create_index("ix_shares_job_id", "shares", ["job_id"])
    op.create_table(
        "sweeps",
        sa.Column("id", sa.String(32), primary_key=True),
        sa.Column("created_at", sa.DateTime, nullable=False),
        sa.Column("definition_json", sa.Text, nullable=False),
        sa.Column("parameters_json", sa.Text, nullable=False),
        sa.Column("job_ids_json", sa.Text, nullable=False),
    )


def downgrade() -> None:
    op.drop_table("sweeps")
    op.drop_table("shares")
    op.drop_table("jobs")

-- The job store schema as orbitdeck created it before Alembic migrations (SQLAlchemy create_all of
-- execution/store.py at commit 7a51609), dumped from SQLite. tests/api/test_store_migrations.py builds a
-- database from it, fills it, and checks that the migrations upgrade it keeping every row.
CREATE TABLE jobs (
	id VARCHAR(32) NOT NULL, 
	kind VARCHAR(32) NOT NULL, 
	name VARCHAR(200), 
	spec_json TEXT NOT NULL, 
	spec_hash VARCHAR(64) NOT NULL, 
	status VARCHAR(16) NOT NULL, 
	progress FLOAT NOT NULL, 
	message TEXT NOT NULL, 
	created_at DATETIME NOT NULL, 
	started_at DATETIME, 
	finished_at DATETIME, 
	error_msg TEXT, 
	error_diagnostic TEXT, 
	result_key VARCHAR(32), 
	result_status TEXT, 
	summary_json TEXT, 
	attempts INTEGER NOT NULL, 
	cancel_requested BOOLEAN NOT NULL, 
	cached_from VARCHAR(32), 
	sweep_id VARCHAR(32), 
	PRIMARY KEY (id)
);
CREATE INDEX ix_jobs_spec_hash ON jobs (spec_hash);
CREATE INDEX ix_jobs_sweep_id ON jobs (sweep_id);
CREATE INDEX ix_jobs_created_at ON jobs (created_at);
CREATE INDEX ix_jobs_status ON jobs (status);
CREATE TABLE shares (
	token_sha256 VARCHAR(64) NOT NULL, 
	job_id VARCHAR(32) NOT NULL, 
	created_at DATETIME NOT NULL, 
	PRIMARY KEY (token_sha256)
);
CREATE INDEX ix_shares_job_id ON shares (job_id);
CREATE TABLE sweeps (
	id VARCHAR(32) NOT NULL, 
	created_at DATETIME NOT NULL, 
	definition_json TEXT NOT NULL, 
	parameters_json TEXT NOT NULL, 
	job_ids_json TEXT NOT NULL, 
	PRIMARY KEY (id)
);

/** Child process for the crash test: adds participants one transaction at a time and prints each acknowledged count. */
import { StudyStore } from '../../src/study/node/storage.ts';

const store = await StudyStore.open(process.argv[2], { journal: null });
const pad = 'p'.repeat(2000);
for (let i = 1; ; i++) {
  store.addParticipant({
    id: i,
    tokenHash: `${i}`.padStart(64, '0'),
    pattern: 0,
    assignment: { participant: i, pattern: 0, trials: [{ index: 0, sampleId: pad, stimuli: [] }] },
    createdAt: new Date().toISOString(),
    age: null,
    gender: null,
    simulated: true,
  });
  process.stdout.write(`${i}\n`);
}

export { default } from '../models/coupled/training-cost.ts';
